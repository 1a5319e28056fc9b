# A simple two-link planar arm on a post: proves the loader is not hard-wired to the human.
name: stick
height: 1.2
radius: 0.2
limbs:
  - {name: base, parent: null, offset: [0, 0, 0], tip: [0, 0.6, 0], width: 0.08,
     dofs: {Y: null}}
  - {name: upper, parent: base, offset: [0, 0.6, 0], tip: [0.4, 0, 0], width: 0.05,
     dofs: {Z: [-90, 90]}}
  - {name: lower, parent: upper, offset: [0.4, 0, 0], tip: [0.3, 0, 0], width: 0.04,
     dofs: {Z: [-150, 150]}}
