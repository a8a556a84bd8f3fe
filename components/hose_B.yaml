component: hose_B
kind: hose
description: "hose with its connectors `hose_B`, identified from bench/hose_B_bare_steady.csv and bench/hose_B_with_connectors_steady.csv by hydronet bench fit"
identified_from: [bench/hose_B_bare_steady.csv, bench/hose_B_with_connectors_steady.csv]
bore: 22 mm
length: 1 m
roughness: 0 mm
friction_scale: 1.00507
laminar_reynolds: 2000
turbulent_reynolds: 4000
connectors: 2
connector_bore: 13 mm
connector_k: 0.996345
connector_reynolds: 100
