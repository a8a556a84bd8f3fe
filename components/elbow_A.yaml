component: elbow_A
kind: elbow
description: "elbow `elbow_A`, identified from bench/elbow_A_steady.csv by hydronet bench fit"
identified_from: [bench/elbow_A_steady.csv]
bore: 16 mm
k: 0.907244
critical_reynolds: 100
