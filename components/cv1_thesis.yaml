# The type-1 check valve at the thesis's figures (section 4.1): it opens when the pressure
# difference exceeds 0.5 bar (about 0.1 L/min) and is fully open at 3.5 % of the largest
# measured flow, about 16 L/min. Area, discharge coefficient and seat leakage are the bench
# part's (components/cv1.yaml, a comparable build identified by `hydronet bench fit`, which
# cracks at 0.18 bar and opens fully at 34 L/min). Used by networks/ginaf_manifold.yaml.
component: cv1_thesis
kind: check_valve
description: "check valve type 1 at the thesis's crack pressure and full-open flow (4.1), the bench cv1's area and leakage"
max_area: 120.063 mm^2
full_open_flow: 16 L/min
crack_pressure: 0.5 bar
discharge_coefficient: 0.65
leak_area: 0.00999492 mm^2
leak_transition_flow: 0.00622809 L/min
