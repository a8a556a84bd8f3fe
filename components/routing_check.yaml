# A light one-way element of the damper manifold's routing (docs/ginaf.md, "Check valves").
# ASSUMPTION: the thesis's model (eq. 3.23, figures 2.8, 2.9, 3.19) sends the piston flow
# only through the type-3/type-4 set and the rod flow only through the type-2/type-5 set,
# and adds no loss for that routing beyond the valve set and the appendages' stagnation
# loss. hydronet's type-2/3 valves are symmetric, so two one-way elements do the routing;
# they are given the smallest loss a real directional element would have: a light poppet
# (0.05 bar) as large as the type-B gallery (22 mm bore, 380 mm^2), fully open at the bench
# check valve's 34 L/min (components/cv1.yaml), with a seat leakage of 0.05 mm^2 (five
# times the type-1 valve's: a light poppet seats less tightly; with the type-1's 0.01 mm^2
# the light law near zero flow left the front corner's RK4 convergence, the table-driven box
# run and the adaptive ramp run on rounding floors, tests/sim_convergence.rs, sim_tables.rs,
# vehicle_adaptive.rs).
component: routing_check
kind: check_valve
description: "light one-way routing element of the GINAF manifold (ASSUMPTION: 0.05 bar, 380 mm^2)"
max_area: 380 mm^2
full_open_flow: 34 L/min
crack_pressure: 0.05 bar
discharge_coefficient: 0.65
leak_area: 0.05 mm^2
leak_transition_flow: 0.00622809 L/min
