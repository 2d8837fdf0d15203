# The demo elite skydiver's truth (issue 12): the body and coefficients that
# fly configs/demo/elite.yaml's recording (synth.subject, with synth.lag:
# the flown pose lags the recorded one by 0.08 s).  The default subject
# with less drag and damping (C_D 0.85 -> 0.7, C_yaw 0.5 -> 0.35, C_roll
# 0.3 -> 0.22) and the full formulation (the limbs' own
# momentum), while the analysis flies the paper's rigid one (the default)
# without the lag: a model mismatch the fit cannot remove, only reduce.



stature: 1.80        # m, 1.0 .. 2.5; every length scales by stature / 1.80
mass: 80             # kg, 20 .. 250: the body alone, without equipment
jumpsuit: 1.0        # width factor of the trunk, arm and leg solids (not
                     # head, hands, feet): 1.0 tight .. 1.3 baggy, max 1.5.
                     # Side areas scale by it, end areas by its square.
belt: 0              # kg, 0 .. 10: weight belt, a point mass at the pelvis CG

helmet:
  mass: 1.2          # kg, 0 .. 5; 0 = no helmet (and no padding)
  position: [0, 0, 0.13]   # m, helmet CG in the head frame (origin at the
                           # neck joint, Z up the head); default
                           # (0, 0, 0.13) x stature / 1.80
  pad: 0.02          # m, 0 .. 0.1, added to each semi-axis of the head
                     # ellipsoid (0.078 x 0.10 x 0.115 m at 1.80 m)

container:           # parachute container: a uniform rigid box fixed to
                     # the thorax; mass and inertia only (it flies in the
                     # trunk's wake, no aerodynamic area)
  mass: 9            # kg, 0 .. 40: sport rig 9, student rig 12, 0 = none
  size: [0.35, 0.15, 0.50]   # m: width (X), depth (Y), length (Z)
  position: [0, -0.185, 0]   # m, box centre in the thorax frame (origin at
                             # the thorax joint, Y ventral): on the back,
                             # default y = -(0.11 stature/1.80 + depth/2)

aero:                # the six tuned coefficients (model.md 5), each 0 .. 10
  C_D: 0.7           # drag: F = -q (C_D D e + C_L (n - D e)), n = S e, D = e.n
  C_L: 1.0           # lift (the part of the flat-plate normal force across e)
  C_M: 0.05          # segment moment q C_M L (n x e): turns it broadside
  C_pitch: 0.3       # damping about B's X axis (lateral)
  C_yaw: 0.35        # damping about B's Y axis (ventral: yaw when belly-to-earth)
  C_roll: 0.22       # damping about B's Z axis (cranial)
                     # M_damp = -q S_ref l_ref (l_ref / 2V) diag(C_pitch,
                     # C_yaw, C_roll) w_B, S_ref = box-pose area from below,
                     # l_ref = stature
  moment_bias: [0, 0, 0]   # N m, -100 .. 100 each: a constant aerodynamic
                     # moment about the CG in B axes (X, Y, Z), rig or suit
                     # asymmetry; the fit stage can estimate it

air:
  density: 1.2       # kg/m^3, 0 .. 2 (wind tunnel).  Or, instead of it,
                     # altitude: H (m, -500 .. 11000) for the ISA density
                     # 1.225 (1 - 2.25577e-5 H)^4.2559; not both.

gravity: 9.81        # m/s^2

momentum: full       # how limb motion enters the angular momentum balance
                     # (model.md 4).  rigid: the paper's simulator (its
                     # Sec. 2.1, Newton-Euler on one body of changing
                     # inertia, H = I w): the formulation of the paper's
                     # plants, margins and step responses.  full: a limb
                     # sweeping relative to the pelvis carries momentum of
                     # its own, so the pelvis counter-rotates (H = I w +
                     # h_rel; conserves the segments' momentum, model.md 7);
                     # a freqresp plant, sim run or track case can fly it
                     # with `momentum: full` (configs/README.md).