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
  vfh_image:
    sectors: 720  # [36.0, 4320.0]: polar sectors over 360 degrees for a single image
    threshold_low_px: 400.0  # px, [0.0, 1000000000.0]: hysteresis: a sector below this summed disparity is free
    threshold_high_px: 1000.0  # px, [0.0, 1000000000.0]: hysteresis: a sector above this summed disparity is blocked
  vfh:
    blocked_deviation_rad: 1.0  # rad, [0.1, 3.2]: VFH's best direction farther than this from the target counts as blocked (OMPL takes over)
    vfh_return_deviation_rad: 0.35  # rad, [0.0, 3.2]: back from the OMPL path to VFH when VFH's direction is this close to the target
    corridor_sample_m: 0.5  # m, [0.1, 5.0]: spacing of the corridor-boundary samples entered into the histogram as obstacles
    corridor_margin_m: 0.2  # m, [0.0, 5.0]: corridor-boundary samples are enlarged by the vehicle's half-width plus this
    path_lookahead_m: 1.5  # m, [0.5, 20.0]: carrot distance along the OMPL path
    path_max_offset_m: 2.5  # m, [0.2, 20.0]: replan when farther than this from the path
    histogram:
      sectors: 72  # [8.0, 1440.0]: polar histogram sectors over 360 degrees
      threshold_low: 2.0  # [0.0, 1000000.0]: binary histogram hysteresis: a sector below this becomes free
      threshold_high: 5.0  # [0.0, 1000000.0]: binary histogram hysteresis: a sector above this becomes blocked
      vehicle_half_width_m: 0.7  # m, [0.1, 5.0]: half the vehicle's width (obstacle enlargement)
      safety_margin_m: 0.5  # m, [0.0, 5.0]: added to the half-width for the obstacle enlargement
      min_turn_radius_m: 3.0  # m, [0.5, 50.0]: tightest turning radius (histogram masking)
      lateral_accel_mps2: 2.0  # m/s^2, [0.1, 10.0]: turning radius at speed v: max(min radius, v^2 / this)
      wide_valley_rad: 0.35  # rad, [0.05, 6.3]: s_max: valleys wider than this are wide
      mu_target: 5.0  # [0.0, 100.0]: cost weight of the deviation from the target direction (mu1)
      mu_heading: 2.0  # [0.0, 100.0]: cost weight of the deviation from the heading (mu2)
      mu_previous: 2.0  # [0.0, 100.0]: cost weight of the deviation from the previous choice (mu3)
    grid:
      cell_m: 0.25  # m, [0.05, 2.0]: grid cell side
      size_m: 48.0  # m, [5.0, 500.0]: side of the square the grid covers around the vehicle
      decay_time_s: 10.0  # s, [0.1, 600.0]: certainty falls by 1/e every this many seconds
      hit_increment: 0.5  # [0.0, 1.0]: certainty added to a cell holding obstacle cells in a frame
      miss_decrement: 0.3  # [0.0, 1.0]: certainty removed from a cell seen as ground in a frame
      ground_stride_px: 4  # px, [1.0, 64.0]: ground pixels are sampled every this many pixels
      max_range_m: 25.0  # m, [1.0, 200.0]: obstacle cells farther than this are not entered
      active_radius_m: 10.0  # m, [1.0, 100.0]: cells within this distance make the polar histogram
      min_certainty: 0.2  # [0.0, 1.0]: cells below this certainty are not obstacles
    speed:
      max_speed_mps: 6.0  # m/s, [0.1, 30.0]: highest speed the selector commands
      brake_decel_mps2: 1.5  # m/s^2, [0.1, 10.0]: braking used to stop before an obstacle
      standoff_m: 2.0  # m, [0.0, 20.0]: distance kept from the nearest obstacle in the chosen direction
      lateral_accel_mps2: 2.0  # m/s^2, [0.1, 10.0]: lateral acceleration allowed in turns
      turn_lookahead_m: 6.0  # m, [0.5, 50.0]: distance over which a heading change is made
      narrow_valley_fraction: 0.4  # [0.0, 1.0]: speed fraction in the narrowest valley (1 in a wide one)
    planner:
      state_space: dubins  # dubins|reeds_shepp: car-like curves: dubins (forward only) or reeds_shepp (may reverse)
      planner: rrtstar  # rrtstar|bitstar: asymptotically optimal planner
      time_budget_s: 0.1  # s, [0.005, 10.0]: planning time per call
      turning_radius_m: 3.0  # m, [0.5, 50.0]: minimum turning radius of the curves
      planning_radius_m: 16.0  # m, [2.0, 100.0]: half-side of the planning window around the vehicle
      goal_tolerance_m: 1.5  # m, [0.1, 20.0]: a path ends within this distance of the goal
      clearance_m: 0.9  # m, [0.0, 10.0]: least distance from the path to an occupied cell
      raster_cell_m: 0.25  # m, [0.05, 2.0]: resolution of the validity raster
      max_edge_m: 20.0  # m, [0.5, 200.0]: RRT*'s longest tree edge (long edges find a narrow gap sooner in a 100 ms budget)
      path_step_m: 0.5  # m, [0.05, 5.0]: spacing of the returned path's poses
  corridor_view:
    lookahead_m: 10.0  # m, [1.0, 100.0]: target point this far ahead along the centerline
    station_window_back_m: 15.0  # m, [0.0, 500.0]: corridor segments this far behind the vehicle's station count for inside
    station_window_ahead_m: 40.0  # m, [1.0, 1000.0]: corridor segments this far ahead of the vehicle's station count for inside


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
  dense_stereo:
    cost: zncc  # sad|zncc: window comparison: sad (mean absolute difference) or zncc
    min_disparity_px: 0  # px, [0.0, 1024.0]: smallest disparity searched
    num_disparities: 64  # [2.0, 1024.0]: number of disparities searched
    window_px: 9  # px, [3.0, 51.0]: correlation window side (odd)
    texture_min_grey: 3.0  # grey, [0.0, 100.0]: windows with a grey-level standard deviation below this are bland and left unknown
    min_confidence: 0.02  # [0.0, 1.0]: matches whose confidence (best minus competing correlation peak) is below this are left unknown
    lr_max_diff_px: 1  # px, [-1.0, 16.0]: left-right check tolerance; -1 disables it
    subpixel: true  # parabola fit through the correlation peak and its neighbours
    band_rows: 64  # rows, [8.0, 4096.0]: rows per processing band (bounds cost-volume memory)
  contour:
    obstacle_height_m: 0.25  # m, [0.02, 3.0]: cutting surface above the ground: points higher than this are obstacles
    overhead_clearance_m: 2.0  # m, [0.1, 20.0]: cutting surface too high to hit: points above it are passed underneath
    obstacle_max_range_m: 20.0  # m, [1.0, 1000.0]: the obstacle volume ends at this horizontal range from the camera (farther points are not obstacles)
    range_band_m: 2.0  # m, [0.1, 100.0]: width of each band of the quantised range image
    range_band_count: 8  # [1.0, 32.0]: number of range bands (the last is open-ended)
