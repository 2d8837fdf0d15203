# Section 4.3, PC6a "modified torso": the Student's PC6 with the torso
# tilting instead of rotating (abdomen theta = 2.5 deg, psi = 0; thorax
# theta = 0.5 deg, psi = 0; values are degrees per rad of signal, as in the
# paper's Table 1), renormalised to unit norm.  The paper's Abdomen joint
# is our Lumbar joint.  Run it on the Student's session.
description: "Sec. 4.3 PC6a: Student PC6 with modified torso, renormalised"
neutral: pca
terms:
  - pattern:
      pc: 6
      edits:
        - {dof: Lumbar.theta, set: 2.5}
        - {dof: Lumbar.psi, set: 0}
        - {dof: Thorax.theta, set: 0.5}
        - {dof: Thorax.psi, set: 0}
      normalize: true
    signal: {sine: {amplitude: 1.0, frequency: 1.0}}
