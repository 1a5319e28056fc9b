# Preset cameras for scenes/bar.yaml (seed 4.3.3: predefined views kept in a separate file).
views:
  - {name: overview, projection: perspective, eye: [7.5, 6.5, 9.0], target: [-0.5, 0.6, -0.5], fov: 50}
  - {name: top, projection: parallel, eye: [0, 16, 0.01], target: [0, 0, 0], scale: 5.6}
  - {name: bar_close, projection: perspective, eye: [-1.0, 2.4, 1.5], target: [-3.8, 0.9, -3.0], fov: 55}
  - {name: restaurant, projection: perspective, eye: [-1.5, 3.0, 4.5], target: [3.0, 0.6, -0.8], fov: 55}
