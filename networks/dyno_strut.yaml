# A hydro-pneumatic strut on a dyno: the circuit the independent reference generator
# (refgen/strut.py, docs/independent.md) writes in its own code. The dyno imposes the strut's
# displacement (`strut.x` and `strut.v` of a recording); the load cell reads `strut.F`.
#
#   piston --damper (orifice 20 mm^2)--> gallery --line (fitting, 8 mm, K 0.8)--> accumulator
#   piston --rod_orifice (40 mm^2)-----> rod
#
# Only kinds whose laws are closed forms: `orifice` and `fitting` (the turbulent law with its
# laminar core), the polytropic `accumulator`, the cylinder. The oil in the piston chamber
# and its line is about 0.6 L at the static position (what an `oil_compliance` effect
# compresses; the experiments of experiments/independent/ that need it say so).
circuit: dyno_strut
description: hydro-pneumatic strut on a displacement dyno (independent reference suite)
fluid:
  density: 860 kg/m^3
  kinematic_viscosity: 32 cSt
nodes:
  piston: { kind: chamber, oil_volume: 0.6 L }   # the chamber's oil and its line at x = 0 (for oil_compliance)
  rod: { kind: chamber, oil_volume: 0.3 L }
  gallery: junction
  accumulator:
    kind: accumulator
    precharge_pressure: 50 bar
    gas_volume: 1.0 L
    polytropic_exponent: 1.3
    pressure: 100 bar            # static: oil volume in the accumulator 0.5 L
cylinders:
  strut: { piston: piston, rod: rod, bore: 80 mm, rod_diameter: 50 mm, stroke: 200 mm }
branches:
  damper: { kind: orifice, from: piston, to: gallery, area: 20 mm^2 }
  line: { kind: fitting, from: gallery, to: accumulator, bore: 8 mm, k: 0.8 }
  rod_orifice: { kind: orifice, from: piston, to: rod, area: 40 mm^2 }
