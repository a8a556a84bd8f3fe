# Chassis: frame, cabin and cargo compartment, without fuel and axles (thesis 3.1.2, 3.2.1).
chassis: ginaf_dakar_2008_chassis
mass: 7500 kg              # 11200 kg - 2 x 1500 kg of axles - 700 kg of fuel (3.1.2)
cog_x: -1.408 m            # 32 % of the wheelbase behind the front axle (eq. 3.4-3.5)
cog_z: 1.5117 m            # ASSUMPTION: puts the whole truck's centre of gravity at 1.25 m (chapter 6)
# Inertia by the box formula of eq. 6.2, J = m/12 diag(b^2+h^2, L^2+h^2, L^2+b^2).
# ASSUMPTION: the frame's own mass in a 6.7 x 2.2 x 2.0 m box (the thesis estimates the
# frame's inertia and gives only the enlarged study case of section 6.5: m 11200 kg,
# L 6.7 m, b 2.2 m, h 4.2 m, i.e. 3.8x in roll and 1.9x in pitch).
box_length: 6.7 m
box_width: 2.2 m
box_height: 2.0 m
inertia_scale: 1.0
