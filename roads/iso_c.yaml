# An ISO 8608 class C (average) random road, 200 m, with correlated left and right tracks.
description: ISO 8608 class C random road, 200 m, exponential left-right coherence
road:
  kind: iso8608
  class: C               # Gd(0.1 cycles/m) = 256e-6 m^3 (geometric mean of class C)
  seed: 1
  length: 200 m
  step: 5 cm             # sampling grid; heights are interpolated linearly between points
  n_min: 0.011 1/m       # longest wavelength about 91 m
  n_max: 2.83 1/m        # shortest wavelength about 0.35 m
  waviness: 2
  track_width: 2.10 m    # thesis table 3.1
  coherence_decay: 1     # assumption: gamma(n) = exp(-1 n B)
