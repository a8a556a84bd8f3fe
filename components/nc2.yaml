component: nc2
kind: nc_valve
description: "normally-closed proportional valve type 2 `nc2`, identified from bench/nc2_steady.csv by hydronet bench fit"
identified_from: [bench/nc2_steady.csv]
max_area: 33.0791 mm^2
opening_vs_current:
  - [0 mA, 0.817867]
  - [100 mA, 0.826921]
  - [200 mA, 0.858516]
  - [300 mA, 0.908189]
  - [400 mA, 0.94752]
  - [500 mA, 0.960021]
  - [600 mA, 0.995332]
  - [700 mA, 0.997274]
  - [800 mA, 0.995663]
  - [900 mA, 0.991475]
extra_opening_vs_flow:
  - [50 L/min, 0]
  - [100 L/min, 0.962161]
  - [150 L/min, 0.973774]
  - [200 L/min, 0.994527]
discharge_coefficient: 0.65
critical_reynolds: 12
leak_conductance: 0.0006 L/min/bar
current: 0 mA
