# The vehicle: what `sleipnir drive --config config/vehicle.yaml` talks to. Only the sections that
# differ from the shipped defaults (config/sleipnir.yaml, `sleipnir config` lists every key) are
# here; everything else (the supervisor's deadlines, perception, avoidance, the route follower)
# takes the values the site-visit trials run with.

drive:
  route: "routes/site_visit.rddf"  # the course; `--route FILE` drives another
  control_rate_hz: 20.0            # the autopilot's cycle (the ECU's command timeout is 0.2 s)
  status_period_s: 1.0             # a status line on stderr every second

gps:
  serial:
    device: "/dev/ttyUSB0"  # the Navcom receiver's serial port (NCT binary or NMEA, detected)
    baud: 57600

can:
  bus: "socketcan:can0"     # the ATV's bus; an slcan USB adapter: "slcan:/dev/ttyACM0@500000"
  dbc: "config/atv.dbc"

camera:
  source: "device:0"        # the mirror box's camera (V4L2); "folder:DIR" plays recorded frames
  rate_hz: 10.0
  width_px: 1280            # the full sensor frame: the rig file is calibrated for it
  height_px: 1024

perception:
  rig:
    file: "config/rig_mirror_box.yaml"
    scale: 1.0              # match the full 1280 x 1024 sensor (frames 50 ms old on average on the bench, BENCHMARKS.md)
    mount:                  # the upper virtual camera on the ATV (rear-axle origin, body x forward)
      x_m: 1.0
      y_m: 0.0
      height_m: 1.5
      pitch_rad: 0.15
      yaw_rad: 0.0
      roll_rad: 0.0
  dense_stereo:               # the trials' matching at half scale, doubled for the full sensor:
    num_disparities: 128    # reach in to 2.6 m, as 64 do at half scale
    window_px: 17           # the same angle of view as 9 at half scale (with 9 the dark cans' bodies were bland and unseen)
  dense_detail:             # the whole frame matched at half scale (64 disparities, 9 px: the trials' matching), and
    enabled: true           # at the full sensor only in the fovea (12 to 35 m ahead, +-3 m, up to 1.5 m), where half
                            # scale's ranges are too coarse; the contour map and the grid then work at half scale
    min_range_m: 12.0
    depth_m: 23.0

control:
  autopilot:
    perception: "dense"     # dense area correlation (Marti); "sparse" is the paper's non-pixel stereo
