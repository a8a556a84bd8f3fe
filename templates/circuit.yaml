# {{name}}: one independent suspension corner, scaffolded by `hydronet new circuit {{name}}`.
#
# A plunger cylinder (its piston chamber open to its rod chamber through the piston, so it
# carries p A_stamp, A_stamp the rod area: thesis eq. 3.1 and 3.16) and one accumulator behind
# a damper orifice/check-valve pair: the orifice `bleed` both ways (the rebound damping) and,
# in compression, also the check valve `compression` with its orifice `compression_port`.
# The figures are those of the example van's {{which}} corner (networks/van_{{which}}_corner.yaml);
# change them for your vehicle. All pressures are absolute. Every field's unit, meaning,
# default and thesis section is given beside it; docs/format.md has the whole format.
#
# Try it: `hydronet validate {{name}}.yaml`, `hydronet explain {{name}}.yaml`,
# `hydronet simulate {{name}}.yaml --input sine:20mm:1.5Hz -o {{name}}.csv`.
circuit: {{name}}                  # the circuit's name (required)
description: suspension corner with an accumulator behind an orifice/check-valve damper   # free text (optional)
fluid:                             # the oil (optional; defaults below, ISO VG 32 at 40 degC)
  density: 860 kg/m^3              # oil density, kg/m^3; default 860 (thesis 2.1)
  kinematic_viscosity: 32 cSt      # oil kinematic viscosity, cSt; default 32 (laminar transition of the orifices)
nodes:                             # points of one pressure each (docs/format.md, Nodes)
  piston: chamber                  # the cylinder's piston chamber (no parameters)
  rod: chamber                     # the cylinder's rod chamber (no parameters)
  valve: junction                  # between the check valve and its orifice (no volume, no parameters)
  accumulator:                     # gas-charged accumulator, oil side (thesis 3.1.3.2, eqs. 3.16-3.21)
    kind: accumulator              # node kind: junction, chamber, boundary, accumulator or tank
    precharge_pressure: 40 bar     # gas precharge p0 at the full gas volume, absolute (required)
    gas_volume: {{gas_volume}}     # gas volume V0 at the precharge: the accumulator's size (required)
    polytropic_exponent: 1.3       # n of p V^n = const while driving: 1.0 isothermal, 1.4 adiabatic; default 1.4 (thesis: 1.2)
    pressure: 100 bar              # static pressure p_s after isothermal charging; default the precharge; a vehicle's ride-height control resets it by eq. 3.1
cylinders:                         # hydraulic cylinders (thesis 3.1.3)
  {{cylinder}}:                           # the cylinder's name (a vehicle file maps it to a corner)
    piston: piston                 # its piston-side node (required)
    rod: rod                       # its rod-side node (required)
    bore: {{bore}}                 # piston diameter, mm (or `piston_area`, cm^2)
    rod_diameter: {{rod}}          # rod diameter, mm (or `ring_area`, cm^2): A_stamp = pi d^2 / 4, eq. 3.16
    stroke: {{stroke}}             # total stroke, mm (required)
    static_rate: 0.1               # displacement rate of the static position, -; default 0 (table 5.1); bump stops at -0.4 and +0.6
    velocity: 0 m/s                # compression rate for `hydronet solve`, m/s; default 0
branches:                          # flow paths between two nodes (docs/format.md, Branches)
  rod_passage:                     # holes through the piston joining the two chambers
    kind: orifice                  # sharp-edged orifice, q = Cd a sqrt(2 dp / rho) (eq. 2.10)
    from: piston                   # upstream node for positive flow
    to: rod                        # downstream node
    area: {{passage}}              # flow area a, mm^2 (required)
    discharge_coefficient: 0.65    # Cd, -; default 0.65 (thesis 2.1)
  bleed:                           # the damper's bleed: damps both ways (all of the rebound damping)
    kind: orifice                  # an orifice, as above (eq. 2.10)
    from: piston                   # positive flow in compression: strut to accumulator
    to: accumulator                # the accumulator behind the damper
    area: {{bleed}}                # mm^2; smaller = harder damping (the loss grows with the square of the flow)
  compression:                     # opens in compression only (strut to accumulator)
    kind: check_valve              # spring-loaded poppet (thesis 4.1, eqs. 4.1-4.2)
    from: piston                   # it opens for flow from `from` to `to`
    to: valve                      # into the junction before its orifice
    max_area: 120.063 mm^2         # flow area when fully open, mm^2 (required); as the bench-identified `cv1`
    full_open_flow: 34.1998 L/min  # flow at which the poppet reaches its stop, L/min (required; eq. 4.1)
    crack_pressure: 0.177339 bar   # pressure drop that lifts the poppet, bar; default 0.5 bar
    leak_area: 0.00999492 mm^2     # seat leakage in the blocked direction, mm^2; default 0.01 mm^2
    leak_transition_flow: 0.00622809 L/min   # laminar core of the seat leakage, L/min; default 0.006 L/min
  compression_port:                # the orifice behind the check valve: the extra compression opening
    kind: orifice                  # an orifice (eq. 2.10)
    from: valve                    # after the check valve
    to: accumulator                # into the accumulator
    area: {{port}}                 # mm^2
