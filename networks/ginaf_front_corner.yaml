# One independent front corner of the GINAF Dakar truck (thesis figures 2.5, 2.7, 3.16):
# cylinder, damper manifold with its tubing, accumulator.
#
# Cylinder bore, rod and accumulator size are confidential in the thesis; these are plausible
# values for a truck of this kind (ASSUMPTION, documented in docs/ginaf.md):
# - rod 70 mm: stamp area 38.5 cm^2, which carries a front corner's sprung load at the
#   thesis's static 125 bar (eq. 3.1);
# - bore 78 mm (a plunger-type cylinder, ring area 9.3 cm^2): the bore that gives the thesis's
#   finding of a heavily under-damped truck (damping ratio 0.02-0.16, near 0.05, eq. 5.1,
#   figure 5.11b) with the bench-identified valves; a 100 mm bore gives 0.13-0.61;
# - 2.5 L accumulator precharged to 50 bar: 1.0 L of gas at 125 bar after isothermal charging;
# - polytropic exponent 1.2 while driving (thesis 3.1.3.2).
# Valve currents are the manifold's settings while driving (fixed during a Dakar stage).
circuit: ginaf_front_corner
description: GINAF Dakar 2008, one independent front corner
import:
  manifold: ginaf_manifold.yaml
nodes:
  piston: chamber
  rod: chamber
  accumulator:
    kind: accumulator
    precharge_pressure: 50 bar
    gas_volume: 2.5 L
    polytropic_exponent: 1.2
    pressure: 125 bar
cylinders:
  cylinder: { piston: piston, rod: rod, bore: 78 mm, rod_diameter: 70 mm, stroke: 250 mm, static_rate: 0.2 }   # table 5.1
instances:
  manifold:
    circuit: manifold
    connect: { piston: piston, rod: rod, accumulator: accumulator }
    set:
      compression.nc3_a.current: 400 mA
      compression.nc3_b.current: 400 mA
      compression.prv4.current: 400 mA
      extension.nc2.current: 400 mA
      extension.prv5.current: 400 mA
