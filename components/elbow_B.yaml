component: elbow_B
kind: elbow
description: "elbow `elbow_B`, identified from bench/elbow_B_steady.csv by hydronet bench fit"
identified_from: [bench/elbow_B_steady.csv]
bore: 22 mm
k: 0.764247
critical_reynolds: 100
