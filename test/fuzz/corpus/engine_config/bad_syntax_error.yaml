# expect: 6:1: error: YAML syntax: end of sequence flow not found
schema_version: 1
engine:
  name: "x"
  rated_cam_speed_rad_s: [115
