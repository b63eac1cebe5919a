# unit_fuzz's finding: a complex key escaped as yaml-cpp's bad conversion.
water:
  seabed_depth: 25.0
?   sound_speed: 1530.0
