# Cascaded tanks with the structure of the Schoukens-Mattsson-Wigren-Noel benchmark, as the
# plain Torricelli circuit: a pump whose flow follows a recording (`pump.flow`, the voltage
# times the pump constant) fills the upper tank, which empties by a free jet into the lower
# tank, which empties into a drain. No overflow (no `height`), no sensor saturation: what a
# user would write first, and what `hydronet diagnose` starts from (experiments/independent/
# tanks_*.yaml, recorded by refgen/tanks.py).
#
# Needs the kinds of CONTRACT.md ("Drive anything"): a pump driven by a recording channel
# and the free-outfall branch `outfall` (q = Cd A sqrt(2 max(p_from - p_ref, 0) / rho)).
# Sizes: tanks of 0.006 m^2 (8.7 cm bore); outlets 4.86 and 4.43 mm^2 with Cd 0.6; levels
# at the start the steady state of a 5 V input (pump constant 1 mL/s per V: 0.3 L/min).
circuit: cascaded_tanks
description: two tanks in cascade fed by a pump, Torricelli outflows (no overflow, no saturation)
fluid:
  density: 1000 kg/m^3
  kinematic_viscosity: 1 cSt
nodes:
  sump: { kind: boundary, pressure: 1.01325 bar }
  # the tanks are 0.25 m tall (the rim as a user would measure it; it does not spill in this
  # Torricelli circuit, `overflow: false`): the rim where water leaves may be lower
  upper: { kind: tank, area: 0.006 m^2, level: 0.149904 m, height: 0.25 m, overflow: false, overflow_to: lower, overflow_fraction: 0.5 }
  lower: { kind: tank, area: 0.006 m^2, level: 0.180418 m }
  drain: { kind: boundary, pressure: 1.01325 bar }
branches:
  # the benchmark's input is a voltage held over each 4 s sample (zero-order hold)
  pump: { kind: pump, from: sump, to: upper, flow: 0.3 L/min, hold: true }
  upper_outfall: { kind: outfall, from: upper, to: lower, area: 4.86 mm^2, discharge_coefficient: 0.6 }
  lower_outfall: { kind: outfall, from: lower, to: drain, area: 4.43 mm^2, discharge_coefficient: 0.6 }
