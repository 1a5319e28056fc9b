# The seed's bar scenario (4.3.2.2): a bar with a counter and glasses, a restaurant with
# tables and chairs, an exit door. Three actors come in through the door one after another
# (1.6 s apart), walk around the props and each other, each picks up a glass at the counter,
# carries it to a table, puts it down, gestures and leaves by the door; 560 frames, 22.4 s at
# 25 fps. The camera cuts between perspective views and a parallel top view kept in
# bar_views.yaml. Each actor's commands are chained on the completion of the previous one
# (after:), as the seed's external task controller did with the motion structure's callbacks.
name: bar
fps: 25
length: 560
render: {size: [640, 480], style: wireframe, format: mp4}
floor: {size: [8, 6.4], colour: [0.78, 0.76, 0.70]}
areas:
  - {name: bar, rect: [-3.2, -3.2, 1.6, -1.3], colour: [0.62, 0.42, 0.30]}
  - {name: restaurant, rect: [-3.0, -0.2, 4.0, 3.2], colour: [0.45, 0.55, 0.42]}
  - {name: exit, rect: [-4.0, -0.9, -3.0, 0.9], colour: [0.35, 0.45, 0.65]}
props:
  - {name: counter, kind: counter, position: [-1.1, -2.6], size: [3.6, 1.05, 0.6]}
  - {name: glass1, kind: glass, on: counter, position: [-2.4, -2.45]}
  - {name: glass2, kind: glass, on: counter, position: [-1.1, -2.45]}
  - {name: glass3, kind: glass, on: counter, position: [0.2, -2.45]}
  - {name: door, kind: door, position: [-3.96, 0.0], size: [1.2, 2.1, 0.08], facing: 90}
  - {name: table1, kind: table, position: [-2.1, 1.5]}
  - {name: chair1, kind: chair, position: [-2.1, 2.3], facing: -90}
  - {name: table2, kind: table, position: [2.4, 1.7]}
  - {name: chair2, kind: chair, position: [3.2, 1.7], facing: 180}
  - {name: table3, kind: table, position: [2.2, -0.9]}
  - {name: chair3, kind: chair, position: [3.0, -0.9], facing: 180}
  - {name: table4, kind: table, position: [0.2, 1.3]}
  - {name: chair4, kind: chair, position: [0.2, 2.1], facing: -90}
  - {name: stool1, kind: stool, position: [1.4, -2.6]}
  - {name: stool2, kind: stool, position: [-1.75, -1.45]}
views: bar_views.yaml
camera: overview
timeline:
  # Each comes in facing its way to the counter, and each who follows goes further left than
  # the one ahead, so their ways in fan out from the door. They leave by distinct places in
  # the exit area (near: anywhere within 0.25 m of it will do), where they are removed.
  # ann: the far glass to table 3, a wave, out
  - {at: 0, create_actor: {name: ann, position: [-3.4, 0.0], facing: 28, colour: [0.92, 0.42, 0.36]}}
  - {at: 1, id: ann_fetch, actor: ann, skill: pick_up, args: [glass3]}
  - {after: ann_fetch, id: ann_serve, actor: ann, skill: put_down, args: [glass3, table3]}
  - {after: ann_serve, id: ann_wave, actor: ann, skill: wave}
  - {after: ann_wave, id: ann_out, actor: ann, skill: walk_to, args: ["-3.4,-0.7"], params: {near: 0.25}}
  - {after: ann_out, remove: ann}
  # bob: the middle glass to table 4, round the stool, a nod, out
  - {at: 40, create_actor: {name: bob, position: [-3.4, 0.0], facing: 40, colour: [0.36, 0.56, 0.92]}}
  - {at: 41, id: bob_fetch, actor: bob, skill: pick_up, args: [glass2]}
  - {after: bob_fetch, id: bob_serve, actor: bob, skill: put_down, args: [glass2, table4]}
  - {after: bob_serve, id: bob_nod, actor: bob, skill: nod_times, params: {times: 2}}
  - {after: bob_nod, id: bob_out, actor: bob, skill: walk_to, args: ["-3.4,0.7"], params: {near: 0.25}}
  - {after: bob_out, remove: bob}
  # cid: looks around the room as he comes in (head and neck only, while walking), takes the
  # near glass to table 1, waves with the left hand, out
  - {at: 80, create_actor: {name: cid, position: [-3.4, 0.0], facing: 62, colour: [0.40, 0.78, 0.44]}}
  - {at: 81, id: cid_look, actor: cid, skill: look_around}
  - {at: 81, id: cid_fetch, actor: cid, skill: pick_up, args: [glass1]}
  - {after: cid_fetch, id: cid_serve, actor: cid, skill: put_down, args: [glass1, table1]}
  - {after: cid_serve, id: cid_wave, actor: cid, skill: wave_hand, params: {times: 2, arm: left}}
  - {after: cid_wave, id: cid_out, actor: cid, skill: walk_to, args: ["-3.3,0.0"], params: {near: 0.25}}
  - {after: cid_out, remove: cid}
  # the camera: the door, the counter, the carrying from above, the tables, the way out
  - {at: 100, camera: bar_close}
  - {at: 205, camera: top}
  - {at: 262, camera: restaurant}
  - {at: 385, camera: overview}
