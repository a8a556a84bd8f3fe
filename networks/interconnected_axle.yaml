# An interconnected (cross-connected) hydro-pneumatic axle of a heavy vehicle, from published
# figures: piston 110 mm, rod 90 mm, 9.25 MPa static pressure, 1.2 L of gas at the static
# state, polytropic exponent n = 1.4 (issue 21). Each side has its own accumulator; each side's
# rod chamber is connected to the OTHER side's accumulator (the roll link of figure 2.6):
#
#   left.piston  --left.piston_valve-->  left.accumulator   --left.rod_valve-->   right.rod
#   right.piston --right.piston_valve--> right.accumulator  --right.rod_valve-->  left.rod
#
# Closed forms (tests/interconnected_axle.rs checks each against hydronet):
# - static force per strut  F = p_s (A_piston - A_ring) = p_s A_rod = 58.85 kN;
# - heave: each accumulator takes its own piston flow minus the other side's ring flow, the
#   rod (stamp) flow A_rod v, so k_heave = n p_s A_rod^2 / V_s = 436.9 kN/m per strut, as an
#   independent strut's;
# - roll (left compresses, right extends): the left accumulator takes A_piston v from its
#   piston and A_ring v from the right rod chamber, k_roll = n p_s (A_piston + A_ring)^2 / V_s
#   = 1726 kN/m per strut, (A_piston + A_ring)^2 / A_rod^2 = 3.95 times the independent strut's;
# - the valves are fixed orifices (Cd 0.65): over a cycle x = X sin(w t) each dissipates
#   (8/3) X^3 w^2 rho alpha^3 / (2 Cd^2 a^2), alpha the cylinder area that drives its flow
#   (A_piston through the piston valve, A_ring through the rod valve); the gas returns its work.
#
# ASSUMPTIONS (not published): the valve areas (80 mm^2 piston side, 40 mm^2 rod side:
# 36 bar and 16 bar of loss at 0.5 m/s), the 300 mm stroke with the static position at 0.3 of
# it (90 mm to the compression bump stop, 210 mm to the extension stop), the 40 bar precharge (which
# only sets the accumulator's size, V0 = V_s p_s / p0 = 2.775 L; driving is polytropic about
# the static state).
circuit: interconnected_axle
description: cross-connected hydro-pneumatic axle (piston 110 mm, rod 90 mm, 9.25 MPa, 1.2 L gas at the static state, n = 1.4)
nodes:
  left.piston: chamber
  left.rod: chamber
  right.piston: chamber
  right.rod: chamber
  left.accumulator: { kind: accumulator, precharge_pressure: 40 bar, static_gas_volume: 1.2 L, pressure: 9.25 MPa, polytropic_exponent: 1.4 }
  right.accumulator: { kind: accumulator, precharge_pressure: 40 bar, static_gas_volume: 1.2 L, pressure: 9.25 MPa, polytropic_exponent: 1.4 }
cylinders:
  left.strut: { piston: left.piston, rod: left.rod, bore: 110 mm, rod_diameter: 90 mm, stroke: 300 mm, static_rate: 0.3 }
  right.strut: { piston: right.piston, rod: right.rod, bore: 110 mm, rod_diameter: 90 mm, stroke: 300 mm, static_rate: 0.3 }
branches:
  left.piston_valve: { kind: orifice, from: left.piston, to: left.accumulator, area: 80 mm^2 }
  left.rod_valve: { kind: orifice, from: left.accumulator, to: right.rod, area: 40 mm^2 }
  right.piston_valve: { kind: orifice, from: right.piston, to: right.accumulator, area: 80 mm^2 }
  right.rod_valve: { kind: orifice, from: right.accumulator, to: left.rod, area: 40 mm^2 }
