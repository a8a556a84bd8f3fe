# One independent front corner of the GINAF Dakar truck (thesis figures 2.5, 2.7, 3.16):
# cylinder, damper manifold with its tubing, accumulator.
#
# Cylinder areas and accumulator size are confidential in the thesis (6.4: front and rear
# cylinders share outside dimensions, the internal ones differ). Derived in docs/ginaf.md
# ("Derivation"):
# - stamp area A_piston - A_ring = 43.60 cm^2: eq. 3.1, the front cylinder force at the design
#   load (54.5 kN, from the masses and the hardpoints) over the thesis's static 125 bar;
# - ring area 4.0 cm^2 (ASSUMPTION): a plunger-type cylinder; the smallest ring of a buildable
#   annulus (1.7 mm radial gap); the damping ratio by eq. 5.1 as the thesis computes it falls
#   with the ring, but the passive losses keep it above 0.05 (docs/ginaf.md);
# - 2.5 L accumulator precharged to 56.8 bar (ASSUMPTION): 1.14 L of gas at 125 bar after
#   isothermal charging, the cylinder stiffness 251 kN/m that keeps the earlier heave
#   frequency for the heavier sprung corner (2952 kg);
# - polytropic exponent 1.2 while driving (thesis 3.1.3.2).
# Valve currents are the manifold's settings while driving (fixed during a Dakar stage).
# ASSUMPTION (the thesis does not give the truck's currents): the type-2 valve at 600 mA,
# the larger of the two currents of its fast-flow test (table 4.2), the setting that brings
# eq. 5.1 towards the thesis's 0.05 (docs/ginaf.md, derivation 3); the type-3 valves and the
# relief valves at 400 mA, the current of the relief valves' flow-step tests (crack 60 / 54
# bar). (The type-3 valves at 600 mA too would give 0.069 instead of 0.074 at the front,
# but put the front corner's RK4 step convergence, tests/sim_convergence.rs, on an error
# floor of 1e-7: docs/ginaf.md.)
circuit: ginaf_front_corner
description: GINAF Dakar 2008, one independent front corner
import:
  manifold: ginaf_manifold.yaml
nodes:
  piston: chamber
  rod: chamber
  accumulator:
    kind: accumulator
    precharge_pressure: 56.8 bar
    gas_volume: 2.5 L
    polytropic_exponent: 1.2
    pressure: 125 bar
cylinders:
  cylinder: { piston: piston, rod: rod, piston_area: 47.6 cm^2, ring_area: 4 cm^2, stroke: 250 mm, static_rate: 0.2 }   # table 5.1
instances:
  manifold:
    circuit: manifold
    connect: { piston: piston, rod: rod, accumulator: accumulator }
    set:
      compression.nc3_a.current: 400 mA
      compression.nc3_b.current: 400 mA
      compression.prv4.current: 400 mA
      extension.nc2.current: 600 mA
      extension.prv5.current: 400 mA
