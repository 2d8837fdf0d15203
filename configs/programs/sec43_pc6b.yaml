# Section 4.3, PC6b "ergonomically modified torso and neutral pose": torso
# tilt like the Instructor's (abdomen theta = 1.5 deg, thorax theta = 2 deg,
# no axial rotation) around a neutral pose whose shoulders' internal
# rotation is decreased by 35 deg (forearms raised).  Internal rotation is
# +psi at the right shoulder and -psi at the left one (mirror rule,
# model.md 6), hence -35 / +35.  Renormalised.
description: "Sec. 4.3 PC6b: torso tilt 1.5/2 deg, shoulders' internal rotation -35 deg"
neutral:
  from: pca
  edits:
    - {dof: RightShoulder.psi, add: -35}
    - {dof: LeftShoulder.psi, add: 35}
terms:
  - pattern:
      pc: 6
      edits:
        - {dof: Lumbar.theta, set: 1.5}
        - {dof: Lumbar.psi, set: 0}
        - {dof: Thorax.theta, set: 2}
        - {dof: Thorax.psi, set: 0}
      normalize: true
    signal: {sine: {amplitude: 1.0, frequency: 1.0}}
