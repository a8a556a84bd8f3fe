# GINAF Dakar rally truck, 2008 (thesis J.A. Razenberg, TU/e 2009, chapter 3 and table 3.1).
# One file per subsystem, as Project Chrono::Vehicle writes vehicles; every figure the thesis
# gives is used as given, every figure it keeps confidential (appendix B) is a plausible value
# for a truck of this kind, marked ASSUMPTION with its reason (also in docs/ginaf.md).
#
# Axis system (thesis 3.1.1): x forward, y left, z up; origin at the front axle centre on the
# road.
vehicle: ginaf_dakar_2008
description: GINAF Dakar rally truck 2008, hydro-pneumatic suspension (Timoney double wishbones)
wheelbase: 4.40 m          # table 3.1
speed: 77 km/h             # chapters 5 and 6: the ramp test
start: 20 m                # front axle 10 m before the ramp of roads/ramp.yaml (0.47 s at 77 km/h)
chassis: ginaf_dakar_2008/chassis.yaml
front_axle: { file: ginaf_dakar_2008/axle.yaml, x: 0 m }
# Thesis 3.1.2 / appendix A: the rear axle is the front axle turned 180 degrees about the
# vertical axis and moved back by the wheelbase.
rear_axle: { file: ginaf_dakar_2008/axle.yaml, x: -4.40 m, rotated: true }
fuel: ginaf_dakar_2008/fuel.yaml
# The hydraulics: the front corners are independent (one circuit each, the same file twice),
# the rear axle is one cross-linked circuit (the roll compensator, thesis 2.3). The cylinders'
# end stops (section 3.3.2: stiff springs beyond -0.4 / +0.6 of the stroke) are on, because
# the truck flies after the ramp and its wheels hang at full extension; friction and
# position-dependent damping stay off in this baseline (section 6.1).
# ASSUMPTION: end-stop stiffness 20 kN/mm at the cylinder (a rubber stop; not in the thesis);
# the snubber window (eq. 6.1, figure 6.2) rises over the last 0.3 of displacement rate before
# each stop (inert while snubber_damping is 0, as here).
suspension:
  - circuit: ../networks/ginaf_front_corner.yaml
    cylinders: { cylinder: FL }
    forces: { bump_stop_stiffness: 20 kN/mm, snubber_width: 0.3 }
  - circuit: ../networks/ginaf_front_corner.yaml
    cylinders: { cylinder: FR }
    forces: { bump_stop_stiffness: 20 kN/mm, snubber_width: 0.3 }
  - circuit: ../networks/ginaf_rear_axle.yaml
    cylinders: { RL.cylinder: RL, RR.cylinder: RR }
    forces: { bump_stop_stiffness: 20 kN/mm, snubber_width: 0.3 }
