component: fitting_B
kind: fitting
description: "fitting `fitting_B`, identified from bench/fitting_B_steady.csv by hydronet bench fit"
identified_from: [bench/fitting_B_steady.csv]
bore: 22 mm
k: 0.356334
critical_reynolds: 100
