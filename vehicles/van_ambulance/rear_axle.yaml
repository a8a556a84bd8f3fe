# The van's rear axle: independent double wishbones (an ambulance conversion's low-floor
# rear), the cylinder from the body to the lower arm. LEFT corner, axle coordinates (x
# forward from the axle centre), static position; placed without rotation.
#
# ASSUMPTION (no data): a 0.44 m lower arm and a shorter 0.34 m upper arm (camber gain), the
# toe link behind the axle, the cylinder on the lower arm 0.26 m from its pivot: an
# installation ratio near 0.58.
axle: van_rear_axle
geometry: double_wishbone
track: 1.74 m              # ASSUMPTION: a 4.5 t van's rear track (single tyres)
axle_mass: 220 kg          # ASSUMPTION: 2 x 75 kg unsprung plus 70 kg of subframe and differential on the body
unsprung_mass: 75 kg       # ASSUMPTION: wheel and tyre, brake, hub, upright, half the arms and drive shaft
sprung_cog: [0 m, 0 m, 0.35 m]   # ASSUMPTION: the differential's height
tyre_radius: 0.355 m       # ASSUMPTION: 235/65 R16 C, as the front
tyre_stiffness: 280 kN/m
tyre_damping: 500 N*s/m
hardpoints:
  lower_arm_front:  [ 0.20 m, 0.30 m, 0.24 m]
  lower_arm_rear:   [-0.20 m, 0.30 m, 0.24 m]
  lower_ball_joint: [ 0.00 m, 0.74 m, 0.20 m]
  upper_arm_front:  [ 0.15 m, 0.36 m, 0.52 m]
  upper_arm_rear:   [-0.15 m, 0.36 m, 0.53 m]
  upper_ball_joint: [-0.01 m, 0.70 m, 0.50 m]
  tie_rod_inner:    [-0.16 m, 0.32 m, 0.27 m]   # toe link on the subframe
  tie_rod_outer:    [-0.16 m, 0.72 m, 0.26 m]
  wheel_centre:     [ 0.00 m, 0.87 m, 0.312 m]  # 0.355 m less the static tyre deflection (43 mm at 12.1 kN)
  cylinder_top:     [ 0.00 m, 0.50 m, 0.72 m]
  cylinder_bottom:  [ 0.00 m, 0.56 m, 0.23 m]
