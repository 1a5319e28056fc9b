# Three actors greet the camera: a wave, a bow and a nod, then arms out and a look around.
name: greetings
fps: 25
length: 100
render: {size: [640, 480], style: shaded}
floor: {size: [8, 6]}
areas:
  - {name: stage, rect: [-2.5, -1.5, 2.5, 1.5], colour: [0.55, 0.45, 0.35]}
props:
  - {name: table, kind: table, position: [0, -2.2]}
  - {name: glass, kind: glass, on: table, position: [0.1, -2.2]}
  - {name: chair, kind: chair, position: [2.5, 1.8], facing: 180}
actors:
  - {name: ann, position: [-1.3, 0], facing: -90, colour: [0.9, 0.4, 0.35]}
  - {name: bob, position: [0, 0], facing: -90, colour: [0.35, 0.55, 0.9]}
  - {name: cid, position: [1.3, 0], facing: -90, colour: [0.4, 0.8, 0.45]}
cameras:
  - {name: front, eye: [0, 1.6, 6.5], target: [0, 0.9, 0], fov: 45}
  - {name: top, projection: parallel, eye: [0, 10, 0.01], target: [0, 0, 0], scale: 3.5}
camera: front
timeline:
  - {at: 0, actor: ann, skill: wave}
  - {at: 5, actor: bob, skill: bow}
  - {at: 10, actor: cid, skill: nod_times, params: {times: 3}}
  - {at: 45, actor: bob, skill: arms_out}
  - {at: 50, actor: ann, skill: look_around}
  - {at: 60, camera: top}
  - {at: 80, camera: front}
  - {at: 70, actor: bob, skill: lower_left_arm}
  - {at: 70, actor: bob, skill: lower_right_arm}
