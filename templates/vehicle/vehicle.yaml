# {{name}}: a vehicle scaffolded by `hydronet new vehicle {{name}}`: the example 4.5 t van
# (vehicles/van_ambulance.yaml) with McPherson struts at the front and double wishbones at
# the rear, one hydro-pneumatic circuit per corner. Change the figures to your vehicle's.
#
# One file per subsystem, as Project Chrono::Vehicle writes vehicles: this top file names the
# chassis, the axles, the fuel and the suspension circuits. Every value takes a unit.
# Axis system (thesis 3.1.1): x forward, y left, z up; origin at the front axle centre on the
# road. Try it: `hydronet validate {{name}}.yaml`, `hydronet explain {{name}}.yaml`,
# `hydronet simulate {{name}}.yaml --road ramp.yaml -o ramp.csv` (a road file, e.g. the
# shipped roads/ramp.yaml).
vehicle: {{name}}              # the vehicle's name (required, first line)
description: 4.5 t van with hydro-pneumatic struts, McPherson front and double-wishbone rear   # free text (optional)
wheelbase: 3.665 m             # front to rear axle, m (required; the GINAF truck's is 4.40 m, table 3.1)
speed: 60 km/h                 # forward speed held by the cruise control, km/h; default 77 km/h (thesis chapters 5-6)
start: 20 m                    # road position of the front axle at t = 0, m; default 0 (10 m before the shipped ramp)
chassis: {{parts}}chassis.yaml # frame, cab and body without fuel and axles (a file, or the fields inline)
front_axle: { file: {{parts}}front_axle.yaml, x: 0 m }        # the front axle file, placed at x = 0 (required: the origin)
rear_axle: { file: {{parts}}rear_axle.yaml, x: -3.665 m }     # the rear axle, at x = -wheelbase; add `rotated: true` for a front axle turned 180 degrees (thesis appendix A)
fuel: {{parts}}fuel.yaml       # the fuel as one mass (optional; default none)
# The hydraulics: a list of circuits and the corner (FL, FR, RL, RR) each of their cylinders
# drives; each corner takes exactly one cylinder. The same file twice is two independent
# circuits; a circuit with two cylinders (an interconnected axle) maps both.
suspension:                    # the circuits on the cylinders (required)
  - circuit: {{parts}}front_corner.yaml      # a circuit file, relative to this file
    cylinders: { strut: FL }                 # CYLINDER: CORNER
    forces: { bump_stop_stiffness: 5 kN/mm } # additional cylinder forces (thesis 3.3.2): end stops beyond -0.4 / +0.6 of the stroke, kN/mm; default 0 (off)
  - circuit: {{parts}}front_corner.yaml      # the same file again: a second, independent circuit
    cylinders: { strut: FR }                 # its cylinder drives the front right corner
    forces: { bump_stop_stiffness: 5 kN/mm } # as above
  - circuit: {{parts}}rear_corner.yaml       # the rear corners' circuit (a larger cylinder on the lower arm)
    cylinders: { cylinder: RL }              # rear left
    forces: { bump_stop_stiffness: 5 kN/mm } # as above
  - circuit: {{parts}}rear_corner.yaml       # again, independent
    cylinders: { cylinder: RR }              # rear right
    forces: { bump_stop_stiffness: 5 kN/mm } # as above
# Other `forces` (all default 0, off): snubber_damping (kN*s/m, eq. 3.6), snubber_width (-,
# default 0.1), friction_force (N, figure 3.15), friction_velocity (m/s, default 0.01).
