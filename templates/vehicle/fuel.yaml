# {{name}}'s fuel as one mass (thesis 3.1.3.1, 6.6).
fuel: {{name}}_fuel            # this subsystem's name
mass: 60 kg                    # fuel on board, kg (required)
x: -2.20 m                     # position along the vehicle (negative: behind the front axle), m (required)
y: 0 m                         # lateral position, m; default 0
z: 0.45 m                      # height above the road, m (required)
mode: welded                   # `welded` moves with the body; `free` slides fore-aft on the spring below (section 6.6); default welded
stiffness: 1000 N/m            # fore-aft spring of the free fuel, N/m; default 1000 (section 6.6)
damping: 0 N*s/m               # fore-aft damping of the free fuel, N*s/m; default 0
