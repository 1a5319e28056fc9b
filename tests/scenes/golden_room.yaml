# A small room for the golden-image tests: two actors mid-gesture, furniture, an area.
name: golden_room
fps: 25
length: 20
floor: {size: [6, 5]}
areas:
  - {name: rug, rect: [-1.5, -1.0, 1.5, 1.0], colour: [0.6, 0.3, 0.3]}
props:
  - {name: counter, kind: counter, position: [0, -2.0], size: [2.4, 1.05, 0.5]}
  - {name: glass, kind: glass, on: counter, position: [0.4, -2.0]}
  - {name: table, kind: table, position: [1.8, 1.2]}
  - {name: chair, kind: chair, position: [2.5, 1.2], facing: 180}
actors:
  - {name: ann, position: [-0.7, 0], facing: -90, colour: [0.9, 0.4, 0.35]}
  - {name: bob, position: [0.7, 0], facing: -120, colour: [0.35, 0.55, 0.9]}
cameras:
  - {name: perspective, eye: [1.5, 2.2, 5.5], target: [0, 0.8, 0], fov: 50}
  - {name: parallel, projection: parallel, eye: [4, 6, 4], target: [0, 0.5, 0], scale: 2.6}
timeline:
  - {at: 0, actor: ann, skill: wave}
  - {at: 0, actor: bob, skill: bow}
