# {{name}}'s front axle: McPherson struts. Hardpoints of the LEFT corner in axle coordinates
# (x forward from the axle centre, y left, z up from the road) at the static (design)
# position; the right corner is mirrored in y. The strut is the hydro-pneumatic cylinder: its
# length (top mount to lower mount) is the cylinder length, and hydronet computes the
# installation ratio r_i (eq. 3.1) from these points.
axle: {{name}}_front_axle      # this subsystem's name
geometry: mcpherson            # corner linkage: `mcpherson` or `double_wishbone`; default double_wishbone (thesis appendix A)
track: 1.72 m                  # distance between the wheel centres, m (required; twice the wheel centre's y)
axle_mass: 170 kg              # the whole axle, kg (required): what is not unsprung rides on the body (thesis 3.1.2)
unsprung_mass: 65 kg           # per corner at the wheel centre: wheel, tyre, hub, upright, half the arm, kg (required)
sprung_cog: [0 m, 0 m, 0.35 m] # where the sprung axle parts sit, from the axle centre, m (required)
tyre_radius: 0.355 m           # unloaded tyre radius, m (required; table 3.1)
tyre_stiffness: 280 kN/m       # vertical tyre stiffness, kN/m (required; section 6.1)
tyre_damping: 500 N*s/m        # vertical tyre damping while in contact, N*s/m; default 0
hardpoints:                    # m, left corner, static position
  lower_arm_front:  [ 0.20 m, 0.38 m, 0.22 m]   # lower arm's front bush on the body
  lower_arm_rear:   [-0.15 m, 0.40 m, 0.23 m]   # lower arm's rear bush on the body
  lower_ball_joint: [ 0.00 m, 0.78 m, 0.20 m]   # lower arm to upright (offset from the strut axis)
  tie_rod_inner:    [-0.16 m, 0.36 m, 0.29 m]   # tie rod on the steering rack (held straight)
  tie_rod_outer:    [-0.14 m, 0.74 m, 0.27 m]   # tie rod on the upright's steering arm
  wheel_centre:     [ 0.00 m, 0.86 m, 0.32 m]   # on the upright: tyre radius less the static tyre deflection
  strut_top:        [-0.02 m, 0.62 m, 0.90 m]   # strut top mount on the body
  strut_bottom:     [ 0.00 m, 0.70 m, 0.42 m]   # strut lower mount on the upright (on the strut axis)
