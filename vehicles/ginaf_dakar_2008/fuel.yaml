# Fuel: 700 kg in two tanks near the rear axle (thesis 3.1.3.1, 6.6).
fuel: ginaf_dakar_2008_fuel
mass: 700 kg
x: -3.646 m                # ASSUMPTION: where the 60/40 split (table 3.1: CoG 1.76 m behind the front axle) puts it, 0.75 m ahead of the rear axle
z: 1.0 m                   # ASSUMPTION: tanks between the chassis beams
mode: welded               # baseline (6.1): held by a stiff spring; `free` slides on the spring below (6.6)
stiffness: 1000 N/m        # section 6.6
