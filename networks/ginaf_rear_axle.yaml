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
# ASSUMPTIONS (confidential in the thesis, docs/ginaf.md): rod 56 mm (stamp area 24.6 cm^2 for
# the lighter rear corner load at the thesis's static 113 bar); bore 66 mm (plunger-type like
# the front: damping ratio 0.02-0.10, the thesis's heavily under-damped finding, eq. 5.1);
# a 1.6 L accumulator precharged to 45.2 bar (0.65 L of gas at 113 bar), sized so the rear's
# heave frequency matches the front's (gas-spring stiffness 128 kN/m for 1490 kg against
# 222 kN/m for 2610 kg).
circuit: ginaf_rear_axle
description: GINAF Dakar 2008, rear axle with hydraulic roll compensator
import:
  manifold: ginaf_manifold.yaml
nodes:
  RL.piston: chamber
  RL.rod: chamber
  RR.piston: chamber
  RR.rod: chamber
  RL.accumulator: { kind: accumulator, precharge_pressure: 45.2 bar, gas_volume: 1.6 L, polytropic_exponent: 1.2, pressure: 113 bar }
  RR.accumulator: { kind: accumulator, precharge_pressure: 45.2 bar, gas_volume: 1.6 L, polytropic_exponent: 1.2, pressure: 113 bar }
cylinders:
  RL.cylinder: { piston: RL.piston, rod: RL.rod, bore: 66 mm, rod_diameter: 56 mm, stroke: 250 mm, static_rate: 0.35 }
  RR.cylinder: { piston: RR.piston, rod: RR.rod, bore: 66 mm, rod_diameter: 56 mm, stroke: 250 mm, static_rate: 0.35 }
instances:
  RL.manifold:
    circuit: manifold
    connect: { piston: RL.piston, rod: RR.rod, accumulator: RL.accumulator }
    set: &currents
      compression.nc3_a.current: 400 mA
      compression.nc3_b.current: 400 mA
      compression.prv4.current: 400 mA
      extension.nc2.current: 400 mA
      extension.prv5.current: 400 mA
  RR.manifold:
    circuit: manifold
    connect: { piston: RR.piston, rod: RL.rod, accumulator: RR.accumulator }
    set: *currents
