# One side of a car with its front and rear struts linked front to rear (the interconnected
# pitch suspension of the Hydrolastic and Hydragas cars): each strut has its own gas spring
# behind a damper orifice, and a wide pipe joins the two struts' piston chambers.
#
# Defining behaviour: in pitch (front compressing as fast as the rear extends) the oil runs
# through the link from one strut to the other and the gas springs see little of it, so the
# hydraulics resist pitch much less than heave; a bump under the front wheel pressurises the
# rear strut about as much as the front one (it lifts the rear, which reduces pitch). In
# heave both struts push into their own gas springs and nothing runs through the link.
# Unlike the GINAF rear axle (section 2.3), which links each side's rod chamber to the other
# side's piston chamber and so stiffens roll, this link joins like chambers and softens pitch.
#
# Modelling with the existing kinds: the struts are plungers whose rod side breathes to the
# atmosphere (a 1 bar boundary through a breather), so each strut displaces its piston area
# into the piston chamber; the link is a `hose`.
#
# ASSUMPTIONS (a small car's side; no thesis figures): struts of 12 cm^2 piston area (4 cm^2
# ring, breathing), 4.8 kN static force at 40 bar; 0.6 L gas springs precharged to 25 bar
# (0.375 L of gas at 40 bar), n = 1.4; damper orifices 8 mm^2; a 25 mm link 3 m long.
circuit: pitch_link_side
description: front-rear interconnected (pitch-linked) struts of one side
nodes:
  F.piston: chamber
  F.rod: chamber
  R.piston: chamber
  R.rod: chamber
  atmosphere: { kind: boundary, pressure: 1.01325 bar }
  F.accumulator: &spring { kind: accumulator, precharge_pressure: 25 bar, gas_volume: 0.6 L, polytropic_exponent: 1.4, pressure: 40 bar }
  R.accumulator: *spring
cylinders:
  F.strut: &strut { piston: F.piston, rod: F.rod, piston_area: 12 cm^2, ring_area: 4 cm^2, stroke: 200 mm, static_rate: 0.5 }
  R.strut: { <<: *strut, piston: R.piston, rod: R.rod }
branches:
  F.damper: { kind: orifice, from: F.piston, to: F.accumulator, area: 8 mm^2 }
  R.damper: { kind: orifice, from: R.piston, to: R.accumulator, area: 8 mm^2 }
  F.breather: { kind: orifice, from: F.rod, to: atmosphere, area: 100 mm^2 }
  R.breather: { kind: orifice, from: R.rod, to: atmosphere, area: 100 mm^2 }
  link: { kind: hose, from: F.piston, to: R.piston, bore: 25 mm, length: 3 m }
