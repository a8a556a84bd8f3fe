# The blocked road of thesis section 6.8 (figure 6.12): rectangular blocks 1 m long and 10 cm
# high, every 10 m in each wheel track, the left and right tracks alternating, over 200 m.
description: thesis section 6.8 blocked road, 1 m x 10 cm blocks every 10 m per track, alternating
road:
  kind: blocks
  first: 30 m          # first left-track block: 10 m ahead of the vehicles' start (20 m), like the ramp
  spacing: 10 m        # thesis: 10 m between blocks of one wheel
  offset: 5 m          # right-track blocks halfway between the left ones (alternating)
  block_length: 1 m    # thesis: 1 m
  height: 10 cm        # thesis: 10 cm
  road_length: 200 m   # thesis: 200 m
  track_width: 2.10 m  # thesis table 3.1
