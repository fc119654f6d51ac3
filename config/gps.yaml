# GPS receiver, its decoding, the GPS + odometry localization and the simulator's emulated receiver.
# Every key is optional: a missing key keeps the default shown here (`sleipnir config` lists them
# all with units and ranges). Units are in the key names or the comments.

gps:
  decoder:
    protocol: auto              # auto | nmea | navcom; auto: the first verified sentence or frame decides
    nmea:
      accept_missing_checksum: false  # refuse (count as truncated) sentences without *hh
      max_sentence_chars: 120         # chars from $ to the checksum; longer lines are garbage
    navcom:
      velocity_lsb_mps: 0.1     # m/s per LSB of the 0xB1 velocities. UNSETTLED: gpsd uses 0.1 since
                                # 2019, 2^-10 (0.0009765625) before; confirm with the Navcom manual
      max_frame_bytes: 2048     # bytes; a longer NCT length field is treated as garbage
      output_interval_s: 0.0    # s between PVT blocks requested at start-up; 0 = every new solution
  serial:
    device: /dev/ttyUSB0
    baud: 57600                 # bit/s, 8N1: 4800, 9600, 19200, 38400, 57600 or 115200

navigation:
  gps_localization:
    heading_min_speed_mps: 1.0  # m/s; below it the GPS track is noise and the heading is held
    max_speed_mps: 30.0         # m/s; a fix jump implying more is rejected and reported
    jump_margin_m: 3.0          # m; shorter jumps are never rejected
    reinit_after_rejections: 5  # consecutive rejected fixes that restart the filter at the fix
    gps_timeout_s: 1.0          # s without an accepted fix: GPS lost (the supervisor stops)
    gps_stale_s: 0.35           # s without an accepted fix: degraded (dead reckoning)
    odometry_timeout_s: 0.5     # s; older wheel speed / steering is not used for prediction
    wheelbase_m: 1.25           # m, ATV axle distance (bicycle model)
    uere_m: 1.5                 # m; fix sigma = uere * HDOP
    min_position_sigma_m: 0.3   # m
    track_sigma_rad: 0.08       # rad, GPS course noise at the threshold speed (falls with speed)
    gps_speed_sigma_mps: 0.3    # m/s
    wheel_speed_sigma_mps: 0.1  # m/s
    accel_sigma_mps2: 2.0       # m/s^2, process noise on speed
    yaw_rate_sigma_rps: 0.2     # rad/s, process noise on heading

sim:
  gps_emulator:
    protocol: navcom            # navcom (NCT 0xB1 PVT) | nmea (GGA + RMC + VTG)
    rate_hz: 10.0               # Hz, 5 to 20
    position_noise_m: 0.0       # m, 1 sigma per horizontal axis
    height_noise_m: 0.0         # m, 1 sigma
    velocity_noise_mps: 0.0     # m/s, 1 sigma per component
    dropout_probability: 0.0    # an epoch is not sent
    no_fix_probability_per_s: 0.0  # 1/s, rate at which no-fix spells begin
    no_fix_duration_s: 2.0      # s
    corrupt_byte_probability: 0.0  # a byte gets one bit flipped
    start_utc_s: 1750000000.0   # s, UTC (Unix) at simulation time 0 (2025-06-15T15:06:40Z)
    geoid_separation_m: -30.0   # m, ellipsoid height minus MSL altitude
    hdop: 0.9
    satellites: 10
    differential: true          # DGPS solution (NCT mode bits, GGA quality 2)
    seed: 1
    navcom:
      velocity_lsb_mps: 0.1     # must match gps.decoder.navcom.velocity_lsb_mps
