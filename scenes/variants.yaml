# Eight variants of the greetings scene: 2 styles x 2 cameras x 2 placements of the actors.
# bas-batch --list scenes/variants.yaml shows them; docs/batch.md describes the format.
base: greetings.yaml
name: greetings-variants
render: {size: [320, 240], format: png}
matrix:
  render.style: [wireframe, shaded]
  render.camera: [front, top]          # every frame through this camera (no cuts)
  actors[name=bob].position:           # bob centre stage, or stepped back
    - [0, 0]
    - [0, -1]
seed: 7
random:                                # reproducible per variant: default_rng([seed, index])
  actors[name=cid].facing: {uniform: [-120, -60]}
