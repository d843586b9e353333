# expect: 5:26: error: engine.rated_cam_speed_rad_s: -115 is out of range (expected a positive number)
schema_version: 1
engine:
  name: x
  rated_cam_speed_rad_s: -115
