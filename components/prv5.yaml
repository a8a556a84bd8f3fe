component: prv5
kind: relief_valve
description: "pressure-relief valve type 5 `prv5`, identified from bench/prv5_steady.csv and bench/prv5_flowstep_400ma_100lpm.csv by hydronet bench fit"
identified_from: [bench/prv5_steady.csv, bench/prv5_flowstep_400ma_100lpm.csv]
max_area: 623.763 mm^2
crack_pressure_vs_current:
  - [0 mA, 16.4034 bar]
  - [100 mA, 24.596 bar]
  - [200 mA, 25.3841 bar]
  - [300 mA, 38.8989 bar]
  - [400 mA, 53.9722 bar]
  - [500 mA, 66.2763 bar]
  - [600 mA, 77.9418 bar]
  - [700 mA, 90.3297 bar]
  - [800 mA, 102.038 bar]
  - [900 mA, 113.466 bar]
opening_vs_current:
  - [0 mA, 0.0114796]
  - [100 mA, 0.0124514]
  - [200 mA, 0.0162763]
  - [300 mA, 0.0219067]
  - [400 mA, 0.0331515]
  - [500 mA, 1]
  - [600 mA, 1]
  - [700 mA, 1]
  - [800 mA, 1]
  - [900 mA, 1]
full_opening_pressure: 9.12693 bar
extra_opening_vs_flow:
  - [50 L/min, 0]
  - [100 L/min, 0.95424]
  - [200 L/min, 2.80575]
discharge_coefficient: 0.65
critical_reynolds: 12
leak_conductance: 0.0006 L/min/bar
overshoot: true
overshoot_gain: 0.59855
overshoot_time_constant: 0.248975 s
current: 400 mA
