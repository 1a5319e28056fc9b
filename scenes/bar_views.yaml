# Preset cameras for scenes/bar.yaml (seed 4.3.3: predefined views kept in a separate file).
views:
  - {name: overview, projection: perspective, eye: [4.2, 4.2, 5.2], target: [-0.8, 0.4, -0.5], fov: 52}
  - {name: top, projection: parallel, eye: [0, 15, 0], target: [0, 0, 0], up: [0, 0, -1], scale: 3.5}
  - {name: bar_close, projection: perspective, eye: [-0.4, 2.3, 1.6], target: [-1.1, 0.9, -2.4], fov: 55}
  - {name: restaurant, projection: perspective, eye: [0.2, 3.8, 5.8], target: [-0.3, 0.5, 0.2], fov: 55}
