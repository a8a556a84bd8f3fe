# The rear axle of the GINAF Dakar truck with its passive hydraulic roll compensator (thesis
# section 2.3, figures 2.6 and 3.17): each side's rod chamber is connected to the other side's
# piston chamber and accumulator through that side's manifold.
#
# The manifold is the same sub-circuit as at the front; only its connections differ:
#   RL.manifold serves RL.piston, RL.accumulator and the rod chamber of RR;
#   RR.manifold serves RR.piston, RR.accumulator and the rod chamber of RL.
# In heave each accumulator takes the stamp flow (A_piston - A_ring) v, as a front corner's;
# in roll one group takes (A_piston + A_ring) v and the other supplies as much: roll stiffness.
#
# Derived in docs/ginaf.md ("Derivation"): stamp area 33.39 cm^2 (eq. 3.1: the rear cylinder
# force at the design load, 37.7 kN, over the thesis's static 113 bar); ring area 3 cm^2
# (ASSUMPTION: a plunger-type cylinder like the front, its ring scaled with the stamp area);
# a 1.8 L accumulator precharged to 49.0 bar (ASSUMPTION: 0.78 L of gas at 113 bar, 194 kN/m
# at the cylinder: the rear's heave frequency 5 % above the front's for its 2045 kg corner,
# small enough a gas volume that the cross-link keeps its defining behaviour, thesis 6.8:
# one compressed rear cylinder raises its accumulator faster than a front corner, and the
# blocked road's rear peaks stand above the front's).
circuit: ginaf_rear_axle
description: GINAF Dakar 2008, rear axle with hydraulic roll compensator
import:
  manifold: ginaf_manifold.yaml
nodes:
  RL.piston: chamber
  RL.rod: chamber
  RR.piston: chamber
  RR.rod: chamber
  RL.accumulator: { kind: accumulator, precharge_pressure: 49.0 bar, gas_volume: 1.8 L, polytropic_exponent: 1.2, pressure: 113 bar }
  RR.accumulator: { kind: accumulator, precharge_pressure: 49.0 bar, gas_volume: 1.8 L, polytropic_exponent: 1.2, pressure: 113 bar }
cylinders:
  RL.cylinder: { piston: RL.piston, rod: RL.rod, piston_area: 36.39 cm^2, ring_area: 3 cm^2, stroke: 250 mm, static_rate: 0.35 }
  RR.cylinder: { piston: RR.piston, rod: RR.rod, piston_area: 36.39 cm^2, ring_area: 3 cm^2, stroke: 250 mm, static_rate: 0.35 }
instances:
  RL.manifold:
    circuit: manifold
    connect: { piston: RL.piston, rod: RR.rod, accumulator: RL.accumulator }
    # ASSUMPTION: the type-2 valve at 600 mA, the others at 400 mA, as at the front
    # (networks/ginaf_front_corner.yaml, docs/ginaf.md derivation 3)
    set: &currents
      compression.nc3_a.current: 400 mA
      compression.nc3_b.current: 400 mA
      compression.prv4.current: 400 mA
      extension.nc2.current: 600 mA
      extension.prv5.current: 400 mA
  RR.manifold:
    circuit: manifold
    connect: { piston: RR.piston, rod: RL.rod, accumulator: RR.accumulator }
    set: *currents
