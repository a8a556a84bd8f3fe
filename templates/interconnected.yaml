# {{name}}: an interconnected (cross-connected) hydro-pneumatic axle, scaffolded by
# `hydronet new circuit {{name}} --template interconnected`.
#
# Two double-acting struts, one per side. Each side's piston chamber feeds its own accumulator
# through a damper orifice; each side's rod chamber is connected to the OTHER side's
# accumulator (the roll link of thesis figure 2.6):
#
#   left.piston  --left.piston_valve-->  left.accumulator   --left.rod_valve-->   right.rod
#   right.piston --right.piston_valve--> right.accumulator  --right.rod_valve-->  left.rod
#
# In heave each accumulator takes its piston flow minus the other side's ring flow, the rod
# flow A_rod v, so the strut is as stiff as an independent one: k_heave = n p_s A_rod^2 / V_s.
# In roll (left compresses, right extends) the left accumulator takes both A_piston v and the
# right ring's A_ring v: k_roll = n p_s (A_piston + A_ring)^2 / V_s, (A_piston + A_ring)^2 /
# A_rod^2 times the heave stiffness (3.95 with these figures). The figures are those of
# networks/interconnected_axle.yaml (piston 110 mm, rod 90 mm, 9.25 MPa, 1.2 L of gas at the
# static state, n = 1.4); change them for your axle. All pressures are absolute. docs/format.md
# has the whole format and the mode definitions.
#
# Try it: `hydronet validate {{name}}.yaml`, `hydronet explain {{name}}.yaml` (heave and roll
# stiffness per strut), `hydronet characterize {{name}}.yaml --corner-mass 3000kg
# --installation-ratio 1 -o out`.
circuit: {{name}}                  # the circuit's name (required)
description: cross-connected hydro-pneumatic axle, each rod chamber on the other side's accumulator   # free text (optional)
fluid:                             # the oil (optional; defaults below, ISO VG 32 at 40 degC)
  density: 860 kg/m^3              # oil density, kg/m^3; default 860 (thesis 2.1)
  kinematic_viscosity: 32 cSt      # oil kinematic viscosity, cSt; default 32 (laminar transition of the orifices)
nodes:                             # points of one pressure each (docs/format.md, Nodes); `side.part` names pair the corners
  left.piston: chamber             # the left strut's piston chamber (no parameters)
  left.rod: chamber                # the left strut's rod chamber (no parameters)
  right.piston: chamber            # the right strut's piston chamber
  right.rod: chamber               # the right strut's rod chamber
  left.accumulator:                # left gas-charged accumulator, oil side (thesis 3.1.3.2, eqs. 3.16-3.21)
    kind: accumulator              # node kind: junction, chamber, boundary, accumulator or tank
    precharge_pressure: 40 bar     # gas precharge p0 at the full gas volume, absolute (required); sets the size V0 = V_s p_s / p0
    static_gas_volume: 1.2 L       # gas volume V_s at the static pressure (or `gas_volume`, V0 at the precharge)
    polytropic_exponent: 1.4       # n of p V^n = const while driving: 1.0 isothermal, 1.4 adiabatic; default 1.4
    pressure: 9.25 MPa             # static pressure p_s; default the precharge; a vehicle's ride-height control resets it by eq. 3.1
  right.accumulator:               # right accumulator, as the left
    kind: accumulator              # node kind
    precharge_pressure: 40 bar     # gas precharge p0, absolute (required)
    static_gas_volume: 1.2 L       # gas volume at the static pressure
    polytropic_exponent: 1.4       # polytropic exponent n, -
    pressure: 9.25 MPa             # static pressure p_s
cylinders:                         # hydraulic cylinders (thesis 3.1.3)
  left.strut:                      # the left strut (a vehicle file maps it to a corner)
    piston: left.piston            # its piston-side node (required)
    rod: left.rod                  # its rod-side node (required)
    bore: 110 mm                   # piston diameter, mm (or `piston_area`, cm^2)
    rod_diameter: 90 mm            # rod diameter, mm (or `ring_area`, cm^2): A_ring = A_piston - pi d^2 / 4
    stroke: 300 mm                 # total stroke, mm (required)
    static_rate: 0.3               # displacement rate of the static position, -; default 0: 90 mm to the compression stop
  right.strut:                     # the right strut, as the left
    piston: right.piston           # its piston-side node
    rod: right.rod                 # its rod-side node
    bore: 110 mm                   # piston diameter
    rod_diameter: 90 mm            # rod diameter
    stroke: 300 mm                 # total stroke
    static_rate: 0.3               # displacement rate of the static position
branches:                          # flow paths between two nodes (docs/format.md, Branches)
  left.piston_valve:               # the left piston chamber's damper orifice
    kind: orifice                  # sharp-edged orifice, q = Cd a sqrt(2 dp / rho) (eq. 2.10)
    from: left.piston              # upstream node for positive flow (compression)
    to: left.accumulator           # downstream node
    area: 80 mm^2                  # flow area a, mm^2 (required): 36 bar of loss at 0.5 m/s
    discharge_coefficient: 0.65    # Cd, -; default 0.65 (thesis 2.1)
  left.rod_valve:                  # the cross-link: left accumulator to the RIGHT rod chamber
    kind: orifice                  # an orifice, as above
    from: left.accumulator         # upstream node for positive flow
    to: right.rod                  # the other side's rod chamber: this is the roll link
    area: 40 mm^2                  # mm^2: 16 bar of loss at 0.5 m/s
  right.piston_valve:              # the right piston chamber's damper orifice
    kind: orifice                  # an orifice
    from: right.piston             # upstream node for positive flow
    to: right.accumulator          # downstream node
    area: 80 mm^2                  # flow area, mm^2
  right.rod_valve:                 # the cross-link: right accumulator to the LEFT rod chamber
    kind: orifice                  # an orifice
    from: right.accumulator        # upstream node for positive flow
    to: left.rod                   # the other side's rod chamber
    area: 40 mm^2                  # flow area, mm^2
