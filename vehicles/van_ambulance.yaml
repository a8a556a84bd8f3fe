# A heavy delivery van / ambulance of 4.5 t on hydro-pneumatic struts (issue 7: the thesis's
# "next customer", chapter 1): McPherson struts at the front, double wishbones at the rear,
# one independent circuit per corner (networks/van_front_corner.yaml, van_rear_corner.yaml).
# No figure here comes from the thesis, which treats only the GINAF truck: every figure is a
# plausible value for a 4.5 t panel van (of the Sprinter / Daily class) built as an
# ambulance, marked ASSUMPTION with its reason.
#
# Axis system (thesis 3.1.1): x forward, y left, z up; origin at the front axle centre on the
# road.
vehicle: van_ambulance
description: 4.5 t ambulance van, McPherson front and double-wishbone rear, hydro-pneumatic struts
wheelbase: 3.665 m         # ASSUMPTION: a 4.5-5 t panel van's middle wheelbase
speed: 60 km/h             # ASSUMPTION: an urban ambulance run (the ramp and ISO road are driven at this)
start: 20 m                # front axle 10 m before the ramp of roads/ramp.yaml
chassis: van_ambulance/chassis.yaml
front_axle: { file: van_ambulance/front_axle.yaml, x: 0 m }
rear_axle: { file: van_ambulance/rear_axle.yaml, x: -3.665 m }
fuel: van_ambulance/fuel.yaml
# Four independent corners. ASSUMPTION: rubber end stops of 5 kN/mm at the cylinder beyond
# -0.4 / +0.6 of the stroke (thesis 3.3.2's stops; a van's bump rubbers are softer than the
# truck's 20 kN/mm).
suspension:
  - circuit: ../networks/van_front_corner.yaml
    cylinders: { strut: FL }
    forces: { bump_stop_stiffness: 5 kN/mm }
  - circuit: ../networks/van_front_corner.yaml
    cylinders: { strut: FR }
    forces: { bump_stop_stiffness: 5 kN/mm }
  - circuit: ../networks/van_rear_corner.yaml
    cylinders: { cylinder: RL }
    forces: { bump_stop_stiffness: 5 kN/mm }
  - circuit: ../networks/van_rear_corner.yaml
    cylinders: { cylinder: RR }
    forces: { bump_stop_stiffness: 5 kN/mm }
