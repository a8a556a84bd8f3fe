# A road read from a CSV profile (x, then the left and right track heights).
description: example profile, a cosine bump in the left track and a 3 cm dip in the right
road:
  kind: profile
  file: example_profile.csv
