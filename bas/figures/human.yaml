# The human figure of the seed (section 4.2.2, Figure 4-2; rest pose Figure 4-10).
#
# An adult about 1.75 m tall. In the rest pose every DOF is 0, every limb is vertical or
# horizontal (but the foot, from the ankle down to the ball) and the figure faces +x with +y up,
# so its right side is +z (right = forward x up).
# Each limb's frame has its origin at its proximal joint and, at rest, the axes of the world.
#   offset : where the limb's joint lies in its parent's frame (metres)
#   tip    : the limb's distal end in its own frame (metres)
#   dofs   : rotations at the joint, degrees, [min, max] (null = unbounded)
#            X bends in the frontal plane, Y turns about the limb's own vertical axis,
#            Z bends in the sagittal plane (+Z swings a hanging limb forward, a standing one
#            backward). Rotations compose in `order` (default XYZ: R = Rx @ Ry @ Rz).
#   width  : drawing thickness, metres
name: human
height: 1.75
radius: 0.3           # bounding circle on the floor for path planning, metres
limbs:
  - {name: body, parent: null, offset: [0, 1.0, 0], tip: [0, 0, 0], width: 0,
     order: YZX,
     dofs: {X: [-45, 45], Y: null, Z: [-90, 45]}}
  # --- pelvis chain -------------------------------------------------------------------
  - {name: pelvis, parent: body, offset: [0, 0, 0], tip: [0, -0.06, 0], width: 0.26,
     dofs: {X: [-15, 15], Y: [-20, 20], Z: [-15, 15]}}
  - {name: l_hip, parent: pelvis, offset: [0, -0.06, 0], tip: [0, 0, -0.055], width: 0.10}
  - {name: r_hip, parent: pelvis, offset: [0, -0.06, 0], tip: [0, 0, 0.055], width: 0.10}
  - {name: l_femur, parent: l_hip, offset: [0, 0, -0.055], tip: [0, -0.45, 0], width: 0.14,
     dofs: {X: [-30, 45], Y: [-70, 70], Z: [-30, 120]}}
  - {name: r_femur, parent: r_hip, offset: [0, 0, 0.055], tip: [0, -0.45, 0], width: 0.14,
     dofs: {X: [-45, 30], Y: [-70, 70], Z: [-30, 120]}}
  - {name: l_tibia, parent: l_femur, offset: [0, -0.45, 0], tip: [0, -0.41, 0], width: 0.10,
     dofs: {Z: [-150, 0]}}
  - {name: r_tibia, parent: r_femur, offset: [0, -0.45, 0], tip: [0, -0.41, 0], width: 0.10,
     dofs: {Z: [-150, 0]}}
  # The foot: the ankle 8 cm above the floor, the foot from it to the ball (14 cm ahead, on the
  # floor); foot Z + lifts the toes (dorsiflexion), - points them (plantarflexion).
  - {name: l_foot, parent: l_tibia, offset: [0, -0.41, 0], tip: [0.14, -0.08, 0], width: 0.09,
     dofs: {X: [-25, 25], Z: [-50, 30]}}
  - {name: r_foot, parent: r_tibia, offset: [0, -0.41, 0], tip: [0.14, -0.08, 0], width: 0.09,
     dofs: {X: [-25, 25], Z: [-50, 30]}}
  # The contact limbs of the sole (issue 19, docs/walking.md "The foot"). The heel: its joint
  # is the heel's point on the floor, 5 cm behind and 8 cm below the ankle; its Z is the
  # foot's roll about that point (- = toes up: a heel strike). The toe: its joint is the ball,
  # its Z the roll of the foot about it (+ = heel up, the toes flat: a heel rise), its Y the
  # twist of the toes from the foot about the vertical through the ball (+ = the toes turned
  # left of the foot; with the toes held on the floor, the foot turned right of them: a left
  # turn on the ball takes it to -turn). Order ZYX (R = Rz @ Ry): with the toe flat on the floor its
  # Y axis is the vertical, whatever the heel rise. A walk fixes the heel from heel strike and
  # pivots about the ball from heel off to toe off; a turn in place pivots the toe's Y about
  # the ball with the heel up (docs/walking.md "Turning in place on the ball").
  - {name: l_heel, parent: l_foot, offset: [-0.05, -0.08, 0], tip: [0.05, 0, 0], width: 0.07,
     dofs: {Z: [-40, 10]}}
  - {name: r_heel, parent: r_foot, offset: [-0.05, -0.08, 0], tip: [0.05, 0, 0], width: 0.07,
     dofs: {Z: [-40, 10]}}
  - {name: l_toe, parent: l_foot, offset: [0.14, -0.08, 0], tip: [0.07, 0, 0], width: 0.08,
     order: ZYX, dofs: {Y: [-70, 70], Z: [-20, 70]}}
  - {name: r_toe, parent: r_foot, offset: [0.14, -0.08, 0], tip: [0.07, 0, 0], width: 0.08,
     order: ZYX, dofs: {Y: [-70, 70], Z: [-20, 70]}}
  # --- spine chain --------------------------------------------------------------------
  - {name: torso, parent: body, offset: [0, 0, 0], tip: [0, 0.50, 0], width: 0.30,
     dofs: {X: [-35, 35], Y: [-45, 45], Z: [-90, 30]}}
  - {name: neck, parent: torso, offset: [0, 0.50, 0], tip: [0, 0.10, 0], width: 0.10,
     dofs: {X: [-30, 30], Y: [-70, 70], Z: [-45, 45]}}
  - {name: head, parent: neck, offset: [0, 0.10, 0], tip: [0, 0.15, 0], width: 0.20,
     dofs: {X: [-30, 30], Y: [-80, 80], Z: [-60, 60]}}
  - {name: l_shoulder, parent: torso, offset: [0, 0.50, 0], tip: [0, 0, -0.18], width: 0.09,
     dofs: {X: [-10, 20], Y: [-15, 15]}}
  - {name: r_shoulder, parent: torso, offset: [0, 0.50, 0], tip: [0, 0, 0.18], width: 0.09,
     dofs: {X: [-20, 10], Y: [-15, 15]}}
  # arm = upper arm (X/Y/Z), biceps = forearm (Z only: the elbow), hand (X and Z), 4.3.6
  - {name: l_arm, parent: l_shoulder, offset: [0, 0, -0.18], tip: [0, -0.30, 0], width: 0.09,
     dofs: {X: [-30, 180], Y: [-90, 90], Z: [-60, 180]}}
  - {name: r_arm, parent: r_shoulder, offset: [0, 0, 0.18], tip: [0, -0.30, 0], width: 0.09,
     dofs: {X: [-180, 30], Y: [-90, 90], Z: [-60, 180]}}
  - {name: l_biceps, parent: l_arm, offset: [0, -0.30, 0], tip: [0, -0.27, 0], width: 0.075,
     dofs: {Z: [0, 150]}}
  - {name: r_biceps, parent: r_arm, offset: [0, -0.30, 0], tip: [0, -0.27, 0], width: 0.075,
     dofs: {Z: [0, 150]}}
  - {name: l_hand, parent: l_biceps, offset: [0, -0.27, 0], tip: [0, -0.18, 0], width: 0.06,
     dofs: {X: [-30, 30], Z: [-70, 70]}}
  - {name: r_hand, parent: r_biceps, offset: [0, -0.27, 0], tip: [0, -0.18, 0], width: 0.06,
     dofs: {X: [-30, 30], Z: [-70, 70]}}
