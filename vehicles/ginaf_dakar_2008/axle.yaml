# One axle of the GINAF Dakar truck: Timoney double wishbones, the cylinder from the chassis to
# the lower arm (thesis 3.2.2, appendix A). Hardpoints of the LEFT corner in axle coordinates
# (x forward from the axle centre, y left, z up from the road) at the static (design) position;
# the right corner is mirrored in y.
#
# ASSUMPTION (hardpoints c01-c09 are confidential, appendix B): plausible points for a 2.10 m
# track and 0.64 m tyres, chosen so the cylinder compresses 0.532 per unit of wheel travel at
# the static position (the installation ratio under which eq. 3.1 gives the thesis's 125 and
# 113 bar, docs/ginaf.md), 0.525-0.57 over the travel; 250 mm of cylinder stroke gives about
# 190 mm of wheel bump and 280 mm of rebound from the front's static position.
axle: ginaf_dakar_2008_axle
track: 2.10 m              # table 3.1
axle_mass: 1500 kg         # "approximately 1500 kg per axle" (3.1.2)
unsprung_mass: 450 kg      # ASSUMPTION per corner: rim and tyre 270 kg, hub, upright and brake 130 kg, half the arms 50 kg
tyre_radius: 0.64 m        # table 3.1
tyre_stiffness: 600 kN/m   # baseline (6.1)
tyre_damping: 2000 N*s/m   # ASSUMPTION: a little damping in the carcass
hardpoints:
  lower_arm_front:  [ 0.25 m, 0.30 m, 0.50 m]
  lower_arm_rear:   [-0.25 m, 0.30 m, 0.50 m]
  lower_ball_joint: [ 0.00 m, 0.92 m, 0.40 m]
  upper_arm_front:  [ 0.20 m, 0.40 m, 0.90 m]
  upper_arm_rear:   [-0.20 m, 0.40 m, 0.90 m]
  upper_ball_joint: [ 0.00 m, 0.86 m, 0.86 m]
  tie_rod_inner:    [ 0.30 m, 0.36 m, 0.55 m]   # steering rack held straight (front), fixed on the subframe (rear)
  tie_rod_outer:    [ 0.28 m, 0.88 m, 0.52 m]   # the steering arm points forward at the front axle, so backward at the rotated rear (appendix A, c08)
  wheel_centre:     [ 0.00 m, 1.05 m, 0.585 m]  # 0.64 m radius less the static tyre deflection (55 mm at 33 kN)
  cylinder_top:     [ 0.00 m, 0.60 m, 1.30 m]
  cylinder_bottom:  [ 0.00 m, 0.64 m, 0.445 m]
