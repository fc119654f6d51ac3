# sleipnir configuration: the shipped defaults (the same values as the defaults in code).
# Every parameter: value, then its unit, allowed range and meaning. `sleipnir config` lists them all;
# a value out of range or an unknown key is refused at load with this file's line number.


navigation:
  speed_profile:
    max_speed_mps: 8.0  # m/s, [0.5, 15.0]: vehicle speed limit for autonomous driving
    max_lateral_accel_mps2: 1.5  # m/s^2, [0.2, 6.0]: lateral acceleration allowed on the centerline's curvature
    max_accel_mps2: 1.0  # m/s^2, [0.1, 4.0]: acceleration of the forward pass
    max_decel_mps2: 1.5  # m/s^2, [0.1, 6.0]: deceleration of the backward pass (braking ahead of lower limits)
    sample_spacing_m: 0.5  # m, [0.05, 10.0]: along-track spacing of the profile's samples
    curvature_window_m: 3.0  # m, [0.5, 50.0]: half-chord of the three-point circle that measures curvature
    start_speed_mps: 0.0  # m/s, [0.0, 15.0]: speed at the first waypoint
    finish_speed_mps: 0.0  # m/s, [0.0, 15.0]: speed at the last waypoint

control:
  route_follower:
    speed_preview_s: 0.5  # s, [0.0, 5.0]: the speed target is read this far ahead at current speed
    speed_preview_min_m: 1.0  # m, [0.1, 10.0]: shortest speed preview (lets the vehicle start from rest)
    progress_window_back_m: 10.0  # m, [1.0, 200.0]: station search window behind the last station
    progress_window_ahead_m: 30.0  # m, [1.0, 500.0]: station search window ahead of the last station
    finish_tolerance_m: 1.5  # m, [0.1, 20.0]: distance from the end station that counts as finished
    pursuit:
      lookahead_min_m: 3.0  # m, [0.5, 20.0]: lookahead at standstill
      lookahead_gain_s: 0.6  # s, [0.0, 3.0]: lookahead added per m/s of speed
      lookahead_max_m: 12.0  # m, [1.0, 50.0]: longest lookahead
      wheelbase_m: 1.3  # m, [0.5, 5.0]: front to rear axle
      max_steering_angle_rad: 0.52  # rad, [0.1, 0.8]: front wheel angle limit
    speed:
      kp_per_mps: 0.35  # 1/(m/s), [0.0, 5.0]: proportional effort per m/s of speed error
      ki_per_m: 0.08  # 1/m, [0.0, 5.0]: integral effort per metre of accumulated error
      integral_limit: 0.4  # [0.0, 1.0]: anti-windup bound on the integral effort
      accel_ff_per_mps2: 0.3  # 1/(m/s^2), [0.0, 2.0]: feed-forward effort per m/s^2 of reference acceleration
      max_accel_mps2: 1.2  # m/s^2, [0.1, 5.0]: rate limit on a rising speed reference
      max_decel_mps2: 2.0  # m/s^2, [0.1, 8.0]: rate limit on a falling speed reference
      brake_deadband: 0.03  # [0.0, 0.5]: small negative efforts coast instead of braking
      hold_brake: 0.3  # [0.0, 1.0]: brake held when stopped with a zero target

sim:
  vehicle:
    wheelbase_m: 1.3  # m, [0.5, 5.0]: front to rear axle
    max_steering_angle_rad: 0.52  # rad, [0.1, 0.8]: front wheel angle limit
    steering_rate_rps: 0.8  # rad/s, [0.05, 5.0]: steering actuator slew rate
    throttle_time_constant_s: 0.25  # s, [0.0, 2.0]: first-order lag of the throttle
    brake_time_constant_s: 0.15  # s, [0.0, 2.0]: first-order lag of the brake
    max_drive_accel_mps2: 2.5  # m/s^2, [0.1, 10.0]: acceleration at full throttle from rest
    max_brake_decel_mps2: 5.0  # m/s^2, [0.1, 10.0]: deceleration at full brake
    top_speed_mps: 15.0  # m/s, [1.0, 40.0]: speed where the drive force fades to zero
    rolling_decel_mps2: 0.15  # m/s^2, [0.0, 2.0]: rolling resistance
    drag_per_m: 0.004  # 1/m, [0.0, 0.1]: aerodynamic drag: deceleration = drag * v^2
  trial:
    physics_dt_s: 0.005  # s, [0.0005, 0.05]: integration step of the vehicle model
    control_rate_hz: 20.0  # Hz, [1.0, 200.0]: rate of the stack's control cycle
    time_limit_s: 0.0  # s, [0.0, 1000000.0]: trial time limit; 0 = three times the profile's time plus 60 s
    start_lateral_offset_m: 0.0  # m, [-50.0, 50.0]: start this far left of waypoint 1
    start_heading_error_rad: 0.0  # rad, [-3.2, 3.2]: start heading minus the first segment's

perception:
  # The sparse stereo matcher (sleipnir stereo --config FILE); these defaults are the paper's configuration.
  # config/stereo.yaml holds the accurate preset that the command uses by default.
  sparse_stereo:
    build_polylines: true  # grow, match and fill polylines (II.C-II.E)
    keep_rough: false  # keep matches whose disparity is only the window's shift
    coarse_to_fine: false  # the paper's coarse grid as a prefilter: fine fields search only near its disparities
    coarse_diameter_px: 21  # px, [5.0, 101.0]: the prefilter's field diameter
    coarse_spacing_px: 16  # px, [1.0, 101.0]: the prefilter's grid spacing
    coarse_margin_px: 6.0  # px, [0.0, 256.0]: fine search reaches this far beyond the coarse neighbours' disparities
    threads: 1  # [1.0, 64.0]: bands of the grid matched in parallel
    raster: points  # points|polylines: what the disparity image holds
    raster_radius_px: 0  # px, [0.0, 20.0]: each point fills a (2 r + 1)^2 square
    features:
      diameter_px: 21  # px, [5.0, 101.0]: receptive field diameter D (paper: 21)
      spacing_px: 16  # px, [1.0, 101.0]: distance between field centres along a grid row (16 for D 21 is the paper's Fig. 2 density)
      grid: hexagonal  # hexagonal|rectangular: tiling of the fields
      min_contrast: 12.0  # grey levels, [0.0, 255.0]: edges weaker than this are no feature
      two_d_ratio: 0.5  # [0.0, 1.0]: a field is C (both orientations) when its weaker contrast is at least this share of the stronger
      max_offset_share: 0.6  # [0.1, 2.0]: an edge counts in a field only within this share of the spacing from the centre (avoids double lines)
      decimation: 2  # [1.0, 4.0]: fields of diameter D / n on the image reduced n times (the paper decimated its large filters for speed)
    matching:
      window_cols: 5  # fields, [1.0, 15.0]: window width along the epipolar line (paper: 5)
      window_rows: 3  # fields, [1.0, 15.0]: window height (paper: 3)
      contrast_weight: 3.0  # [0.0, 50.0]: W of eq. (1) (paper: 3)
      max_disparity_px: 105.0  # px, [1.0, 1024.0]: largest disparity searched; the window slides over ceil(this / spacing) + 1 positions
    refinement:
      enabled: false  # refine each isolated match along the epipolar line (past the paper)
      radius_px: 0  # px, [0.0, 64.0]: search +- this about the isolated disparity; 0 = the grid spacing
      half_width_px: 4  # px, [1.0, 15.0]: correlation window half width
      half_height_px: 3  # px, [0.0, 15.0]: correlation window half height
      min_correlation: 0.8  # [-1.0, 1.0]: weaker correlation peaks are dropped
      left_right_tolerance_px: 1.0  # px, [0.0, 8.0]: the search back from the other view must land this close
      edge_subpixel: true  # re-measure L/C edges with fields centred on them
      subpixel: gradient  # parabola|gradient: subpixel step: parabola through the correlation peak, or gradient (Gauss-Newton on the windows)
      side_windows: true  # also match windows either side of the edge; at a depth step keep the nearer side
      side_windows_reject: false  # drop a match whose side windows disagree
      side_shift_px: 2  # px, [0.0, 10.0]: at a depth step the point moves this far onto the nearer side
    polylines:
      max_disparity_jump_px: 2.0  # px, [0.0, 100.0]: neighbouring fields whose known disparities differ by more do not join
      min_vertices: 2  # [1.0, 1000.0]: shorter chains are dropped
      simplify_tolerance_m: 0.02  # m, [0.0, 10.0]: drop vertex B when |AB| + |BC| - |AC| is below this
