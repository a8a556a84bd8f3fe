# Two water tanks in cascade (the Cascaded Tanks benchmark of Schoukens, Mattsson, Wigren and
# Noel, 2016): a pump lifts water from the reservoir into the upper tank, which empties
# through a small outlet as a free jet into the lower tank, which empties into the reservoir.
# For large pump flows the upper tank reaches its rim and overflows, partly into the lower
# tank (`overflow_fraction`), the rest splashing into the reservoir.
#
# The pump's flow follows a recording: `hydronet simulate networks/cascaded_tanks_overflow.yaml
# --inputs REC.csv` with a channel `pump.flow [L/min]` (the benchmark's pump is driven by a
# voltage; its flow per volt is a calibration, `pump.flow_scale`). The levels are written as
# `upper_tank.level` and `lower_tank.level`, the spill as `upper_tank.q_spill`.
#
# Dimensions: the benchmark does not publish them; these are plausible for its rig (ASSUMPTION):
# tanks of 14 cm diameter (154 cm^2), 25 cm high, outlets of 15 mm^2, so that a pump flow of
# 1.2 L/min holds the upper tank at its rim (h = (Q / (Cd a))^2 / (2 g)), with time constants
# of some minutes against the benchmark's 4 s sampling. The circuit without the upper tank's
# overflow is `overflow: false` on `upper_tank`.
circuit: cascaded_tanks_overflow
description: two tanks in cascade, pump driven by a recording, the upper tank overflowing partly into the lower
fluid:
  density: 998 kg/m^3
  kinematic_viscosity: 1.0 cSt
nodes:
  reservoir: { kind: boundary, pressure: 1.01325 bar }
  upper_tank:
    kind: tank
    area: 154 cm^2
    height: 25 cm
    level: 5 cm
    overflow_to: lower_tank
    overflow_fraction: 0.6
  lower_tank:
    kind: tank
    area: 154 cm^2
    height: 35 cm
    level: 5 cm
branches:
  pump: { kind: pump, from: reservoir, to: upper_tank, flow: 0 L/min }
  upper_outlet: { kind: outfall, from: upper_tank, to: lower_tank, area: 15 mm^2 }
  lower_outlet: { kind: outfall, from: lower_tank, to: reservoir, area: 15 mm^2 }
