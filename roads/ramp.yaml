# The ramp of thesis section 5 (figure 5.1): on the RDW test track in Lelystad, a ramp 6 m
# long rising progressively to 25 cm, driven at 77 km/h. It ends at its crest with a vertical
# drop back to the road, so the truck flies.
description: thesis section 5 ramp, 6 m rising parabolically to 25 cm, vertical drop
road:
  kind: ramp
  start: 30 m          # flat run-up before the foot of the ramp
  length: 6 m          # thesis: 6 m
  height: 25 cm        # thesis: 25 cm
  exponent: 2          # assumption: "progressive" read as a parabola h = H (s/L)^2
  fall: 0 m            # vertical drop after the crest
  road_length: 136 m   # 100 m of flat road after the ramp for the landing
