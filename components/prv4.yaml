component: prv4
kind: relief_valve
description: "pressure-relief valve type 4 `prv4`, identified from bench/prv4_steady.csv and bench/prv4_flowstep_400ma_100lpm.csv by hydronet bench fit"
identified_from: [bench/prv4_steady.csv, bench/prv4_flowstep_400ma_100lpm.csv]
max_area: 508.662 mm^2
crack_pressure_vs_current:
  - [0 mA, 14.8316 bar]
  - [100 mA, 15.4055 bar]
  - [200 mA, 15.9784 bar]
  - [300 mA, 46.2371 bar]
  - [400 mA, 59.9673 bar]
  - [500 mA, 73.0956 bar]
  - [600 mA, 85.8576 bar]
  - [700 mA, 99.3202 bar]
  - [800 mA, 112.017 bar]
  - [900 mA, 124.403 bar]
opening_vs_current:
  - [0 mA, 0.0175479]
  - [100 mA, 0.0193247]
  - [200 mA, 0.0262046]
  - [300 mA, 0.0291401]
  - [400 mA, 0.0413838]
  - [500 mA, 1]
  - [600 mA, 1]
  - [700 mA, 1]
  - [800 mA, 1]
  - [900 mA, 1]
full_opening_pressure: 3.07573 bar
extra_opening_vs_flow:
  - [50 L/min, 0]
  - [100 L/min, 0.912997]
  - [200 L/min, 2.42021]
discharge_coefficient: 0.65
critical_reynolds: 12
leak_conductance: 0.0006 L/min/bar
overshoot: true
overshoot_gain: 0.548793
overshoot_time_constant: 0.298451 s
current: 400 mA
