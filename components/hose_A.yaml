component: hose_A
kind: hose
description: "hose with its connectors `hose_A`, identified from bench/hose_A_bare_steady.csv and bench/hose_A_with_connectors_steady.csv by hydronet bench fit"
identified_from: [bench/hose_A_bare_steady.csv, bench/hose_A_with_connectors_steady.csv]
bore: 16 mm
length: 1 m
roughness: 0 mm
friction_scale: 1.002
laminar_reynolds: 2000
turbulent_reynolds: 4000
connectors: 2
connector_bore: 11 mm
connector_k: 1.09727
connector_reynolds: 100
