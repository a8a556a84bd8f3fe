# {{name}}'s rear axle: double wishbones, the cylinder from the body to the lower arm (as the
# GINAF truck, thesis 3.2.2). LEFT corner, axle coordinates (x forward from the axle
# centre, y left, z up from the road), static position; the right corner is mirrored.
axle: {{name}}_rear_axle       # this subsystem's name
geometry: double_wishbone      # corner linkage: `mcpherson` or `double_wishbone`; default double_wishbone (thesis appendix A)
track: 1.74 m                  # distance between the wheel centres, m (required)
axle_mass: 220 kg              # the whole axle, kg (required; thesis 3.1.2)
unsprung_mass: 75 kg           # per corner at the wheel centre, kg (required)
sprung_cog: [0 m, 0 m, 0.35 m] # sprung axle parts (subframe, differential), from the axle centre, m (required)
tyre_radius: 0.355 m           # unloaded tyre radius, m (required)
tyre_stiffness: 280 kN/m       # vertical tyre stiffness, kN/m (required)
tyre_damping: 500 N*s/m        # vertical tyre damping, N*s/m; default 0
hardpoints:                    # m, left corner, static position (thesis appendix A, c01-c09)
  lower_arm_front:  [ 0.20 m, 0.30 m, 0.24 m]   # lower arm's front bush on the body
  lower_arm_rear:   [-0.20 m, 0.30 m, 0.24 m]   # lower arm's rear bush
  lower_ball_joint: [ 0.00 m, 0.74 m, 0.20 m]   # lower arm to upright
  upper_arm_front:  [ 0.15 m, 0.36 m, 0.52 m]   # upper arm's front bush
  upper_arm_rear:   [-0.15 m, 0.36 m, 0.53 m]   # upper arm's rear bush
  upper_ball_joint: [-0.01 m, 0.70 m, 0.50 m]   # upper arm to upright
  tie_rod_inner:    [-0.16 m, 0.32 m, 0.27 m]   # toe link on the body
  tie_rod_outer:    [-0.16 m, 0.72 m, 0.26 m]   # toe link on the upright
  wheel_centre:     [ 0.00 m, 0.87 m, 0.312 m]  # on the upright
  cylinder_top:     [ 0.00 m, 0.50 m, 0.72 m]   # cylinder's spherical joint on the body
  cylinder_bottom:  [ 0.00 m, 0.56 m, 0.23 m]   # cylinder's joint on the lower arm
