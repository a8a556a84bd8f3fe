# The van's body: frame, cab, ambulance box with its equipment, crew and patient, without
# fuel and axles.
chassis: van_ambulance_chassis
mass: 4050 kg              # ASSUMPTION: 4500 kg gross less 170 + 220 kg of axles and 60 kg of fuel
cog_x: -2.00 m             # ASSUMPTION: the box's load puts 45 % of the weight on the front axle
cog_z: 1.05 m              # ASSUMPTION: a high box body: ~1.0 m for the whole van
# ASSUMPTION: the body's inertia as eq. 6.2's box of its own mass, 5.9 x 2.0 x 2.6 m (length,
# width and height of a high-roof van).
box_length: 5.9 m
box_width: 2.0 m
box_height: 2.6 m
inertia_scale: 1.0
