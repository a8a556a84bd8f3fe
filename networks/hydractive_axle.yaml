# One axle of the Citroen HydrActive system (thesis section 2.2, figures 2.3 and 2.4): two
# struts, each with its wheel accumulator behind a damper orifice, and a centre accumulator
# joined to both wheel accumulators through the stiffness regulator.
#
# - Each strut's piston has a large passage, so its piston and rod chambers share one
#   pressure and the strut displaces the stamp volume (A_piston - A_ring) x into its wheel
#   accumulator through the damper orifice (figure 2.3, as the strut of section 2.1).
# - Lines from each wheel accumulator run to the regulator in the centre; with the regulator
#   open ("soft") the centre accumulator's gas takes part: in heave all three gas volumes
#   spring the axle. With it closed ("firm") each wheel has only its own accumulator.
# - The lines are long and narrow: during a short single-wheel bump little oil reaches the
#   far side (section 2.2: "tubing between the accumulators left and right creates too much
#   pressure loss"), but in a slow roll (a curve) the oil passes from one strut to the other
#   and the accumulators end where they started: the hydraulics give no roll stiffness (the
#   Citroen relies on its mechanical anti-roll bars).
#
# Modelling with the existing kinds: the regulator is one spool that opens or closes both
# lines and the centre accumulator at once; hydronet has no three-port valve, so it is two
# `nc_valve` branches `L.regulator` and `R.regulator` switched together by their current
# (1000 mA open, 0 mA closed, opening 0 then, with a small spool leakage). Set both, e.g.
# `--set L.regulator.current=0mA --set R.regulator.current=0mA` for the firm mode.
#
# ASSUMPTIONS (a mid-size car's front axle; the thesis gives no sizes): struts of 16 cm^2
# piston and 6 cm^2 ring area (10 cm^2 stamp), 5 kN static strut force at 50 bar; three
# 0.5 L spheres precharged to 30 bar (0.3 L of gas each at 50 bar), n = 1.4; damper orifices
# 12 mm^2; lines of 3 mm bore, 1.2 m long from each wheel sphere to the regulator.
circuit: hydractive_axle
description: Citroen HydrActive axle, two wheel accumulators and a switchable centre accumulator (thesis section 2.2)
nodes:
  L.piston: chamber
  L.rod: chamber
  R.piston: chamber
  R.rod: chamber
  L.accumulator: &sphere { kind: accumulator, precharge_pressure: 30 bar, gas_volume: 0.5 L, polytropic_exponent: 1.4, pressure: 50 bar }
  R.accumulator: *sphere
  C.accumulator: *sphere
  L.port: junction              # end of the left line at the regulator
  R.port: junction
  centre: junction              # inside the regulator
cylinders:
  L.strut: &strut { piston: L.piston, rod: L.rod, piston_area: 16 cm^2, ring_area: 6 cm^2, stroke: 200 mm, static_rate: 0.5 }
  R.strut: { <<: *strut, piston: R.piston, rod: R.rod }
branches:
  L.piston_passage: { kind: orifice, from: L.piston, to: L.rod, area: 150 mm^2 }
  R.piston_passage: { kind: orifice, from: R.piston, to: R.rod, area: 150 mm^2 }
  L.damper: { kind: orifice, from: L.piston, to: L.accumulator, area: 12 mm^2 }
  R.damper: { kind: orifice, from: R.piston, to: R.accumulator, area: 12 mm^2 }
  L.line: { kind: hose, from: L.accumulator, to: L.port, bore: 3 mm, length: 1.2 m }
  R.line: { kind: hose, from: R.accumulator, to: R.port, bore: 3 mm, length: 1.2 m }
  L.regulator: &regulator
    kind: nc_valve
    from: L.port
    to: centre
    max_area: 20 mm^2
    opening_vs_current: [[0 mA, 0], [1000 mA, 1]]
    leak_conductance: 0.000001 L/min/bar
    current: 1000 mA            # open: soft mode
  R.regulator: { <<: *regulator, from: R.port, to: centre }
  C.damper: { kind: orifice, from: centre, to: C.accumulator, area: 12 mm^2 }
