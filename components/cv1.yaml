component: cv1
kind: check_valve
description: "check valve type 1 `cv1`, identified from bench/cv1_steady.csv by hydronet bench fit"
identified_from: [bench/cv1_steady.csv]
max_area: 120.063 mm^2
full_open_flow: 34.1998 L/min
crack_pressure: 0.177339 bar
discharge_coefficient: 0.65
leak_area: 0.00999492 mm^2
leak_transition_flow: 0.00622809 L/min
