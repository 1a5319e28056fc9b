# Preset cameras for scenes/bar.yaml (seed 4.3.3: predefined views kept in a separate file).
views:
  - {name: overview, projection: perspective, eye: [4.6, 4.4, 5.6], target: [-0.8, 0.4, -0.6], fov: 52}
  - {name: top, projection: parallel, eye: [0, 15, 0], target: [0, 0, 0], up: [0, 0, -1], scale: 4.4}
  - {name: bar_close, projection: perspective, eye: [-0.6, 2.3, 1.8], target: [-1.8, 0.9, -2.6], fov: 55}
  - {name: restaurant, projection: perspective, eye: [-3.6, 3.6, 5.2], target: [1.0, 0.5, -0.4], fov: 50}
