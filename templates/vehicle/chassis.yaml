# {{name}}'s chassis: frame, cab and body with its load, without fuel and without the axles
# (thesis 3.1.2, 3.2.1).
chassis: {{name}}_chassis      # this subsystem's name
mass: 4050 kg                  # kg (required): the vehicle's mass less the axles and the fuel
cog_x: -2.00 m                 # centre of gravity behind the front axle (negative), m (required); sets the axle loads
cog_y: 0 m                     # centre of gravity, left positive, m; default 0
cog_z: 1.05 m                  # centre of gravity height above the road, m (required; section 6.3 varies it)
# Inertia about the centre of gravity: either a box (eq. 6.2, J = m/12 diag(b^2+h^2,
# L^2+h^2, L^2+b^2)) or `ixx`, `iyy`, `izz` in kg*m^2, not both.
box_length: 5.9 m              # box length L, m
box_width: 2.0 m               # box width b, m
box_height: 2.6 m              # box height h, m
inertia_scale: 1.0             # factor on the inertia, -; default 1 (section 6.5's study)
