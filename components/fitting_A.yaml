component: fitting_A
kind: fitting
description: "fitting `fitting_A`, identified from bench/fitting_A_steady.csv by hydronet bench fit"
identified_from: [bench/fitting_A_steady.csv]
bore: 16 mm
k: 0.432154
critical_reynolds: 100
