# Four people cross a cluttered room at once, each to a different goal: the counter, the
# entrance, the far corner and a table. Every walk is planned by segment subdivision around
# the props (seed 4.4.1) and re-planned when another actor steps into the path.
# (The same room is built through the World API in tests/test_walking.py.)
name: crossing
fps: 25
length: 480
render: {size: [640, 480], style: shaded, format: mp4}
floor: {size: [10, 8], centre: [5, 4]}
areas:
  - {name: entrance, rect: [0.0, 6.5, 1.5, 8.0], colour: [0.3, 0.6, 0.3]}
  - {name: bar, rect: [3.0, 0.0, 7.0, 2.2], colour: [0.6, 0.3, 0.3]}
props:
  - {name: counter, kind: counter, size: [3.0, 1.1, 0.6], position: [5.0, 1.0]}
  - {name: glass, kind: glass, size: [0.08, 0.15, 0.08], position: [4.4, 1.0], on: counter}
  - {name: t1, kind: table, position: [2.5, 4.0]}
  - {name: t2, kind: table, position: [5.0, 4.6]}
  - {name: t3, kind: table, position: [7.5, 4.0]}
  - {name: c1, kind: chair, position: [2.5, 4.9]}
  - {name: c2, kind: chair, position: [4.1, 4.6]}
  - {name: c3, kind: chair, position: [7.5, 3.1]}
  - {name: crate, kind: box, size: [0.8, 0.6, 0.5], position: [8.6, 6.6], facing: 30}
actors:
  - {name: ann, position: [1.0, 7.2], facing: 0, colour: [0.85, 0.35, 0.30]}
  - {name: bob, position: [9.0, 2.5], facing: 180, colour: [0.30, 0.45, 0.85]}
  - {name: cid, position: [1.0, 2.0], facing: -30, colour: [0.30, 0.70, 0.35]}
  - {name: dee, position: [9.2, 7.6], facing: 150, colour: [0.85, 0.75, 0.25]}
cameras:
  - {name: overview, eye: [5, 6.5, 10.5], target: [5, 0.3, 4.2], fov: 48}
  - {name: top, projection: parallel, eye: [5, 14, 4], target: [5, 0, 4], up: [0, 0, -1], scale: 4.6}
camera: overview
timeline:
  - {at: 0, id: ann_go, actor: ann, skill: walk_to, args: [counter]}
  - {at: 0, id: bob_go, actor: bob, skill: walk_to, args: [entrance]}
  - {at: 0, actor: cid, skill: walk_to, args: ["9.0,7.6"]}
  - {at: 0, id: dee_go, actor: dee, skill: walk_to, args: [t1]}
  - {after: ann_go, actor: ann, skill: wave}
  - {after: dee_go, actor: dee, skill: bow}
  - {after: bob_go, actor: bob, skill: turn_to, args: [t2]}
  - {at: 240, camera: top}
