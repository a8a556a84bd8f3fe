# The van's fuel: a 75 L diesel tank ahead of the rear axle.
fuel: van_ambulance_fuel
mass: 60 kg                # ASSUMPTION: 75 L of diesel at 0.83 kg/L, nearly full
x: -2.20 m                 # ASSUMPTION: under the floor, ahead of the rear axle
z: 0.45 m                  # ASSUMPTION: between the frame rails
mode: welded               # baseline: moves with the body
