# One front corner of the van (vehicles/van_ambulance.yaml): a McPherson strut whose cylinder is
# a plunger (the piston chamber open to the rod chamber through the piston, as in a Citroen
# strut, so the strut carries p A_stamp with A_stamp the rod area, eq. 3.1), and one
# accumulator behind a damper orifice/check-valve pair:
# - `bleed`, an orifice both ways: the rebound damping;
# - `compression`, a check valve (the bench-identified `cv1`, components/cv1.yaml) opening
#   from the strut to the accumulator, in series with the orifice `compression_port`: in
#   compression both paths pass, so the van is damped about half as hard in bump as in
#   rebound (the usual ratio of a road damper).
#
# ASSUMPTIONS (no data; a 4.5 t van on 16" tyres, front corner strut force ~9.8 kN):
# - rod 35 mm (A_stamp 9.62 cm^2): about 100 bar static (eq. 3.1), a Citroen-like level;
#   bore 45 mm; stroke 220 mm with the static position at 0.1 of it (110 mm to each stop);
# - 0.5 L accumulator precharged to 40 bar, n = 1.3: 0.2 L of gas at ~100 bar, a wheel rate
#   of ~60 kN/m, a ride frequency of about 1.3 Hz with 940 kg on the corner;
# - bleed 5 mm^2, compression port 6 mm^2, rod passage 150 mm^2 (Cd 0.65): about 25 bar of
#   rebound loss at 0.25 m/s (2.5 kN). The orifices are quadratic, so the damping grows
#   with the speed: the van is well damped over the ramp's landing and lightly damped in
#   small motions (after the ramp the front swings about 1/3 less per cycle,
#   tests/van_roads.rs).
circuit: van_front_corner
description: van front corner, McPherson plunger strut with an accumulator behind an orifice/check-valve damper
import:
  cv1: ../components/cv1.yaml
nodes:
  piston: chamber
  rod: chamber
  valve: junction              # between the check valve and its orifice
  accumulator:
    kind: accumulator
    precharge_pressure: 40 bar
    gas_volume: 0.5 L
    polytropic_exponent: 1.3
    pressure: 100 bar          # start value only: the ride-height control sets it (eq. 3.1)
cylinders:
  strut: { piston: piston, rod: rod, bore: 45 mm, rod_diameter: 35 mm, stroke: 220 mm, static_rate: 0.1 }
branches:
  rod_passage: { kind: orifice, from: piston, to: rod, area: 150 mm^2 }
  bleed: { kind: orifice, from: piston, to: accumulator, area: 5 mm^2 }
  compression: { component: cv1, from: piston, to: valve }
  compression_port: { kind: orifice, from: valve, to: accumulator, area: 6 mm^2 }
