control:
  route_follower:
    pursuit:
      lookahead_min_m: 2.0
  autopilot:
    perception: "sparse"
navigation:
  vfh:
    histogram:
      sectors: 72
sim:
  site_visit:
    camera_scale: 0.25
    obstacles:
      cans: 2
  faults:
    - {type: gps_dropout, at_s: 20, duration_s: 5}
    - "estop_pause@50"
