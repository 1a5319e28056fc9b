# One actor walking along +x at the default pace, seen from its right side (tools/stride_sheet.py
# draws a contact sheet of one stride from it for docs/walking.md).
name: stride
fps: 25
length: 160
floor: {size: [10, 3], colour: [0.78, 0.76, 0.70]}
actors:
  - {name: ann, position: [-3.5, 0], facing: 0, colour: [0.92, 0.42, 0.36]}
cameras:
  - {name: side, projection: parallel, eye: [0, 0.92, 6], target: [0, 0.92, 0], scale: 0.98}
timeline:
  - {at: 0, actor: ann, skill: walk_to, args: ["3.5,0"]}
