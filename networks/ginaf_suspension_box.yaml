# The isolated suspension box of the GINAF Dakar truck (thesis section 3.3, figure 3.9, and
# chapter 5): the hydraulics of all four corners, driven by the measured cylinder
# displacements, without the multi-body model.
#
# FL and FR are two instances of the front corner (ginaf_front_corner.yaml, unchanged): their
# names become FL.cylinder, FL.accumulator, FL.manifold.compression, ...
# The rear is the rear axle with its roll compensator. It is written out here (the same nodes,
# cylinders and two manifold instances as ginaf_rear_axle.yaml) rather than instanced, because
# an instance puts every name under its own prefix: instancing ginaf_rear_axle.yaml as `rear`
# would give `rear.RL.cylinder`, while the thesis (and the recordings) name the corners
# RL and RR. Keep the two files in step; tests/sim_box.rs checks that the rear parameters match.
circuit: ginaf_suspension_box
description: GINAF Dakar 2008, isolated suspension box (four corners, rear roll compensator)
import:
  front: ginaf_front_corner.yaml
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
  FL: { circuit: front }
  FR: { circuit: front }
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
