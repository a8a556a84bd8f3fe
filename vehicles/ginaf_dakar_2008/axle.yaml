# One axle of the GINAF Dakar truck: Timoney double wishbones, the cylinder from the chassis to
# the lower arm (thesis 3.2.2, appendix A). Hardpoints of the LEFT corner in axle coordinates
# (x forward from the axle centre, y left, z up from the road) at the static (design) position;
# the right corner is mirrored in y.
#
# ASSUMPTION (hardpoints c01-c09 are confidential, appendix B): a double wishbone with a
# 0.64 m lower arm and a slightly shorter 0.56 m upper arm (some camber gain), kingpin inclined
# 7 degrees, the steering arm pointing forward (appendix A: c08 points forward at the front
# axle), the tie rod nearly parallel to the lower arm (small bump steer), the cylinder from the
# frame to the lower arm 0.30 m inboard of the lower ball joint: an installation ratio of about
# 0.53 at the static position (the cylinder areas follow from it by eq. 3.1, docs/ginaf.md) and 250 mm of cylinder stroke for about 200 mm of wheel bump and 280 mm of
# rebound. The same values as `VehicleMechanics::ginaf_dakar_2008()` (a test checks).
axle: ginaf_dakar_2008_axle
track: 2.10 m              # table 3.1
axle_mass: 1500 kg         # "approximately 1500 kg per axle" (3.1.2)
unsprung_mass: 300 kg      # ASSUMPTION (appendix C is not published): rim and tyre (~180 kg for a 14.00 R20 on a beadlock rim), hub with brake and hub reduction (~100 kg) and half the rods (~20 kg), the thesis's definition of the unsprung mass (3.1.2)
sprung_cog: [0 m, 0 m, 0.70 m]   # the rest of the axle (900 kg: subframe, inner halves of the rods, cylinders) is sprung (3.1.2); ASSUMPTION: 0.70 m high on the axle line
tyre_radius: 0.64 m        # table 3.1
tyre_stiffness: 600 kN/m   # baseline (6.1)
tyre_damping: 2000 N*s/m   # ASSUMPTION: a little damping in the carcass
hardpoints:
  lower_arm_front:  [ 0.30 m, 0.22 m, 0.44 m]
  lower_arm_rear:   [-0.30 m, 0.22 m, 0.44 m]
  lower_ball_joint: [ 0.00 m, 0.86 m, 0.40 m]
  upper_arm_front:  [ 0.25 m, 0.24 m, 0.88 m]
  upper_arm_rear:   [-0.25 m, 0.24 m, 0.90 m]
  upper_ball_joint: [-0.02 m, 0.80 m, 0.865 m]
  tie_rod_inner:    [ 0.24 m, 0.26 m, 0.52 m]   # steering rack held straight (front), fixed on the subframe (rear)
  tie_rod_outer:    [ 0.24 m, 0.84 m, 0.50 m]   # the steering arm points forward at the front axle, so backward at the rotated rear (appendix A, c08)
  wheel_centre:     [ 0.00 m, 1.05 m, 0.585 m]  # 0.64 m radius less the static tyre deflection (55 mm at 33 kN)
  cylinder_top:     [ 0.00 m, 0.523 m, 1.12 m]
  cylinder_bottom:  [ 0.00 m, 0.564 m, 0.43 m]
