# The van's front axle: McPherson struts. Hardpoints of the LEFT corner in axle coordinates
# (x forward from the axle centre, y left, z up from the road) at the static (design)
# position; the right corner is mirrored in y. The strut is the hydro-pneumatic cylinder:
# `strut_top` is its top mount on the body, `strut_bottom` its lower mount on the upright
# (the strut length is the cylinder length).
#
# ASSUMPTION (no data): a 0.40 m lower A-arm, the strut inclined 10 degrees inward, the lower
# ball joint 44 mm inboard of the strut axis (a steering axis inclined 13 degrees), the tie
# rod behind the axle nearly parallel to the lower arm (rack behind the axle: small bump
# steer); an installation ratio near 0.95 and 110 mm of cylinder travel to each stop.
axle: van_front_axle
geometry: mcpherson
track: 1.72 m              # ASSUMPTION: a 4.5 t van's front track
axle_mass: 170 kg          # ASSUMPTION: 2 x 65 kg unsprung plus 40 kg of subframe and steering on the body
unsprung_mass: 65 kg       # ASSUMPTION: wheel and tyre 32 kg, brake, hub, knuckle, half the arm, the strut tube
sprung_cog: [0 m, 0 m, 0.35 m]   # ASSUMPTION: the subframe's height
tyre_radius: 0.355 m       # ASSUMPTION: a 235/65 R16 C tyre
tyre_stiffness: 280 kN/m   # ASSUMPTION: that tyre at its load pressure (4.75 bar)
tyre_damping: 500 N*s/m    # ASSUMPTION: a little carcass damping
hardpoints:
  lower_arm_front:  [ 0.20 m, 0.38 m, 0.22 m]
  lower_arm_rear:   [-0.15 m, 0.40 m, 0.23 m]
  lower_ball_joint: [ 0.00 m, 0.78 m, 0.20 m]
  tie_rod_inner:    [-0.16 m, 0.36 m, 0.29 m]   # steering rack held straight
  tie_rod_outer:    [-0.14 m, 0.74 m, 0.27 m]   # steering arm pointing backward
  wheel_centre:     [ 0.00 m, 0.86 m, 0.32 m]   # 0.355 m less the static tyre deflection (35 mm at 9.9 kN)
  strut_top:        [-0.02 m, 0.62 m, 0.90 m]   # top mount in the wheel house
  strut_bottom:     [ 0.00 m, 0.70 m, 0.42 m]   # where the strut tube is clamped to the upright
