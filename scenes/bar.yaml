# The seed's bar scenario (4.3.2.2): a bar with a counter and glasses, a restaurant with
# tables and chairs, an exit door. Three actors come in through the door, walk around the
# props and each other, pick up glasses at the counter, carry them to tables, put them down,
# gesture and leave. The camera cuts between perspective views and a parallel top view kept
# in bar_views.yaml. Each actor's commands are chained on the completion of the previous one
# (after:), as the seed's external task controller did with the motion structure's callbacks.
name: bar
fps: 25
length: 900
render: {size: [640, 480], style: wireframe, format: mp4}
floor: {size: [10, 8], colour: [0.78, 0.76, 0.70]}
areas:
  - {name: bar, rect: [-3.6, -4.0, 0.6, -1.8], colour: [0.62, 0.42, 0.30]}
  - {name: restaurant, rect: [-3.6, -0.4, 4.6, 2.2], colour: [0.45, 0.55, 0.42]}
  - {name: exit, rect: [-5.0, 1.6, -3.6, 3.4], colour: [0.35, 0.45, 0.65]}
props:
  - {name: counter, kind: counter, position: [-1.5, -3.0], size: [3.2, 1.05, 0.6]}
  - {name: glass1, kind: glass, on: counter, position: [-2.6, -2.85]}
  - {name: glass2, kind: glass, on: counter, position: [-1.5, -2.85]}
  - {name: glass3, kind: glass, on: counter, position: [-0.4, -2.85]}
  - {name: door, kind: door, position: [-4.96, 2.5], size: [1.2, 2.1, 0.08], facing: 90}
  - {name: table1, kind: table, position: [-2.5, 0.8]}
  - {name: chair1, kind: chair, position: [-2.5, 1.6], facing: -90}
  - {name: table2, kind: table, position: [0.2, 0.8]}
  - {name: chair2, kind: chair, position: [0.2, 1.6], facing: -90}
  - {name: table3, kind: table, position: [2.6, -1.6]}
  - {name: chair3, kind: chair, position: [3.4, -1.6], facing: 180}
  - {name: stool1, kind: stool, position: [4.2, -3.4]}
  - {name: table4, kind: table, position: [2.8, 1.2]}
  - {name: chair4, kind: chair, position: [3.6, 1.2], facing: 180}
views: bar_views.yaml
camera: overview
timeline:
  # ann: a glass from the bar to table 1, a wave, out
  - {at: 0, create_actor: {name: ann, position: [-4.4, 2.5], facing: 0, colour: [0.92, 0.42, 0.36]}}
  - {at: 1, id: ann_fetch, actor: ann, skill: pick_up, args: [glass1]}
  - {after: ann_fetch, id: ann_serve, actor: ann, skill: put_down, args: [glass1, table1]}
  - {after: ann_serve, id: ann_wave, actor: ann, skill: wave}
  - {after: ann_wave, id: ann_out, actor: ann, skill: walk_to, args: ["-4.0,1.9"]}  # the exit
  - {after: ann_out, remove: ann}
  # bob: the far glass to table 3, a nod, out
  - {at: 50, create_actor: {name: bob, position: [-4.4, 2.3], facing: 0, colour: [0.36, 0.56, 0.92]}}
  - {at: 51, id: bob_fetch, actor: bob, skill: pick_up, args: [glass3]}
  - {after: bob_fetch, id: bob_serve, actor: bob, skill: put_down, args: [glass3, table3]}
  - {after: bob_serve, id: bob_nod, actor: bob, skill: nod_times, params: {times: 2}}
  - {after: bob_nod, id: bob_out, actor: bob, skill: walk_to, args: ["-4.0,3.1"]}
  - {after: bob_out, remove: bob}
  # cid: to table 2 first, looks around, then fetches the middle glass for table 4, waves, out
  - {at: 100, create_actor: {name: cid, position: [-4.4, 2.7], facing: 0, colour: [0.40, 0.78, 0.44]}}
  - {at: 101, id: cid_sit, actor: cid, skill: walk_to, args: [table2]}
  - {after: cid_sit, id: cid_look, actor: cid, skill: look_around}
  - {after: cid_look, id: cid_fetch, actor: cid, skill: pick_up, args: [glass2]}
  - {after: cid_fetch, id: cid_serve, actor: cid, skill: put_down, args: [glass2, table4]}
  - {after: cid_serve, id: cid_wave, actor: cid, skill: wave_hand, params: {times: 2, arm: left}}
  - {after: cid_wave, id: cid_out, actor: cid, skill: walk_to, args: ["-3.9,2.5"]}
  - {after: cid_out, remove: cid}
  # the camera
  - {at: 110, camera: bar_close}
  - {at: 220, camera: top}
  - {at: 320, camera: restaurant}
  - {at: 440, camera: overview}
  - {at: 620, camera: restaurant}
  - {at: 760, camera: top}
