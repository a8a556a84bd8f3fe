# Fuel: 700 kg in two tanks near the rear axle (thesis 3.1.3.1, 6.6).
fuel: ginaf_dakar_2008_fuel
mass: 700 kg
x: -5.00 m                 # 0.60 m behind the rear axle: "a little behind the rear axle" (6.6, figure 6.8); with the frame at 32 % of the wheelbase (eq. 3.4) and the unsprung mass of axle.yaml this gives the cylinder-force share 59.1/40.9 of eqs. 3.2-3.3 (docs/ginaf.md)
z: 1.0 m                   # ASSUMPTION: tanks between the chassis beams
mode: welded               # baseline (6.1): held by a stiff spring; `free` slides on the spring below (6.6)
stiffness: 1000 N/m        # section 6.6
