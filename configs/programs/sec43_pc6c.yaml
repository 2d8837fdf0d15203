# Section 4.3, PC6c "ergonomically modified torso, neutral pose, and
# forearms input": PC6b plus both elbows' flexion phi multiplied by 1.7,
# renormalised after editing.
description: "Sec. 4.3 PC6c: PC6b plus both elbows phi x 1.7"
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
        - {dof: "*Elbow.phi", scale: 1.7}
      normalize: true
    signal: {sine: {amplitude: 1.0, frequency: 1.0}}
