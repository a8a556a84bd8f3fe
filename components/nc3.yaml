component: nc3
kind: nc_valve
description: "normally-closed proportional valve type 3 `nc3`, identified from bench/nc3_steady.csv by hydronet bench fit"
identified_from: [bench/nc3_steady.csv]
max_area: 70.4304 mm^2
opening_vs_current:
  - [0 mA, 0.397722]
  - [100 mA, 0.41688]
  - [200 mA, 0.476178]
  - [300 mA, 0.568718]
  - [400 mA, 0.660154]
  - [500 mA, 0.748172]
  - [600 mA, 0.869739]
  - [700 mA, 0.928231]
  - [800 mA, 0.991264]
  - [900 mA, 0.976469]
extra_opening_vs_flow:
  - [50 L/min, 0]
  - [100 L/min, 0.321384]
  - [150 L/min, 0.66046]
  - [200 L/min, 0.993851]
discharge_coefficient: 0.65
critical_reynolds: 12
leak_conductance: 0.0006 L/min/bar
current: 0 mA
