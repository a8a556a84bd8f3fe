# One rear corner of the van (vehicles/van_ambulance.yaml): double wishbones with the cylinder
# on the lower arm (installation ratio ~0.58), the same plunger cylinder and orifice/check-valve
# damper as the front (networks/van_front_corner.yaml), sized for the rear's load.
#
# ASSUMPTIONS (no data; rear corner cylinder force ~19.6 kN):
# - rod 50 mm (A_stamp 19.6 cm^2): about 100 bar static (eq. 3.1); bore 63 mm; stroke 140 mm (120 mm of wheel travel),
#   static position at 0.1 of it;
# - 0.75 L accumulator precharged to 40 bar, n = 1.3: 0.3 L of gas at ~100 bar, a wheel rate
#   of ~55 kN/m, about 1.1 Hz with 1160 kg on the corner, and 2.2x the static pressure at
#   the compression stop (a 0.5 L one would reach 4.5x: `hydronet explain` warns);
# - bleed 7 mm^2, compression port 8 mm^2, rod passage 250 mm^2.
circuit: van_rear_corner
description: van rear corner, double-wishbone plunger cylinder with an accumulator behind an orifice/check-valve damper
import:
  cv1: ../components/cv1.yaml
nodes:
  piston: chamber
  rod: chamber
  valve: junction
  accumulator:
    kind: accumulator
    precharge_pressure: 40 bar
    gas_volume: 0.75 L
    polytropic_exponent: 1.3
    pressure: 100 bar
cylinders:
  cylinder: { piston: piston, rod: rod, bore: 63 mm, rod_diameter: 50 mm, stroke: 140 mm, static_rate: 0.1 }
branches:
  rod_passage: { kind: orifice, from: piston, to: rod, area: 250 mm^2 }
  bleed: { kind: orifice, from: piston, to: accumulator, area: 7 mm^2 }
  compression: { component: cv1, from: piston, to: valve }
  compression_port: { kind: orifice, from: valve, to: accumulator, area: 8 mm^2 }
