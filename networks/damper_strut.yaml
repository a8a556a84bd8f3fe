# The ordinary damper strut of thesis section 2.1 (figure 2.1, eqs. 2.1-2.15): a twin-tube
# damper whose gas chamber is inside the strut. Compressing the strut by x pushes A_ring x
# through the piston orifices into the rod chamber (eq. 2.3) and the stamp volume
# A_stamp x = (A_piston - A_ring) x through the foot orifices into the oil chamber, whose gas
# it compresses (eqs. 2.1-2.7). The strut force is the gas spring p3 A_stamp (eq. 2.8) plus
# the orifice losses on the areas they act on (eqs. 2.10-2.15).
#
# Modelling with the existing kinds:
# - the oil chamber with the gas above it is an `accumulator` node whose static pressure is
#   its precharge (the gas starts at p0, V0 as in eq. 2.7; no isothermal charging);
# - the piston orifices and the foot orifices are `orifice` branches (Cd = 0.65, section 2.1);
# - a real twin-tube damper refills the piston chamber in extension through an intake check
#   valve in the foot, so that the piston chamber does not cavitate: `foot_intake`, the
#   bench-identified check valve `cv1` of the GINAF manifold (components/cv1.yaml), from the
#   oil chamber to the piston chamber. In compression it is shut and only its seat leakage
#   (0.01 mm^2) runs beside the 2 mm^2 foot orifice, as one opening of 2.01 mm^2 (eq. 2.20).
#   (A check valve of 20 mm^2 with a 0.3 bar crack made the Newton iteration fail in
#   extension from a cold start; cv1's identified figures solve.)
#
# ASSUMPTIONS (a passenger-car damper; the thesis gives no sizes): bore 32 mm, rod 12 mm,
# 100 mm stroke, 0.25 L of gas at 6 bar (absolute), n = 1.4 (fast strokes: adiabatic, eq. 2.6);
# piston orifices 14 mm^2 and foot orifices 2 mm^2, which give about 25 bar and 32 bar of loss
# at 1 m/s, a damping force of about 2 kN.
circuit: damper_strut
description: ordinary twin-tube damper strut with its gas chamber inside (thesis section 2.1)
import:
  cv1: ../components/cv1.yaml
nodes:
  piston: chamber            # state 1 of eqs. 2.9-2.12
  rod: chamber               # state 2
  oil_chamber:               # state 3: the oil under the strut's gas chamber
    kind: accumulator
    precharge_pressure: 6 bar
    gas_volume: 0.25 L
    polytropic_exponent: 1.4
    pressure: 6 bar          # static = precharge: the gas is at p0, V0 (eq. 2.7)
cylinders:
  strut: { piston: piston, rod: rod, bore: 32 mm, rod_diameter: 12 mm, stroke: 100 mm }
branches:
  piston_orifices: { kind: orifice, from: piston, to: rod, area: 14 mm^2 }          # a_piston, eq. 2.10
  foot_orifices: { kind: orifice, from: piston, to: oil_chamber, area: 2 mm^2 }     # a_foot, eq. 2.11
  foot_intake: { component: cv1, from: oil_chamber, to: piston }                   # refill in extension
