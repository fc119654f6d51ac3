# sleipnir configuration: the shipped defaults (the same values as the defaults in code), one tree.
# Every parameter: value, then its unit, allowed range and meaning. `sleipnir config` lists them all;
# a value out of range or an unknown key is refused at load with this file's line number.
# Written by `sleipnir config --yaml`.


gps:
  decoder:
    protocol: "auto"  # auto|nmea|navcom: receiver protocol; auto detects it from the stream
    nmea:
      accept_missing_checksum: false  # accept sentences that carry no *hh checksum (otherwise counted truncated)
      max_sentence_chars: 120  # chars, [82.0, 1024.0]: longest sentence accepted, from $ to the checksum
    navcom:
      velocity_lsb_mps: 0.1  # m/s, [0.0001, 1.0]: velocity scale of the 0xB1 PVT block (gpsd: 0.1; before 2019: 2^-10)
      max_frame_bytes: 2048  # bytes, [16.0, 65539.0]: longest NCT frame accepted; a longer length field is garbage
      output_interval_s: 0.0  # s, [0.0, 819.0]: PVT and channel-status interval requested at start-up: 0 (on every new solution), 0.02, 0.04, 0.1, 0.2, 0.5 (the receiver's 50 to 2 Hz) or 1 to 819 in tenths
  serial:
    device: "/dev/ttyUSB0"  # serial device path
    baud: 57600  # bit/s, [4800.0, 115200.0]: line speed, 8N1: 4800, 9600, 19200, 38400, 57600 or 115200

can:
  bus: "slcan:/dev/ttyACM0@500000"  # the vehicle's CAN bus: socketcan:IFACE or slcan:DEVICE@BITRATE
  dbc: "config/atv.dbc"  # DBC file defining the ATV protocol, relative to the project
  log_interface: "can0"  # interface name written in candump logs
  slcan_status_period_s: 0.5  # s, [0.0, 60.0]: an slcan adapter is asked for its status flags this often; its bus errors become error frames (0: never)

camera:
  source: "none"  # none, device:N, device:N+M (two cameras), /dev/videoN or folder:DIR
  rate_hz: 10.0  # Hz, [0.5, 120.0]: frames per second asked of a device; pace of a folder without frames.csv
  width_px: 1280  # px, [16.0, 8192.0]: frame width asked of a capture device
  height_px: 1024  # px, [16.0, 8192.0]: frame height asked of a capture device

perception:
  rig:
    file: "config/rig_mirror_box.yaml"  # rig calibration (rig: mirror_box or two_cameras), relative to the project
    scale: 1.0  # [0.1, 1.0]: the rectified pair is resized by this before matching (0.5: the trials' resolution)
    mount:
      x_m: 1.0  # m, [-20.0, 20.0]: camera forward of the rear-axle origin
      y_m: 0.0  # m, [-20.0, 20.0]: camera left of the origin
      height_m: 1.5  # m, [0.0, 20.0]: camera height above the ground
      pitch_rad: 0.15  # rad, [-1.5, 1.5]: optical axis below the horizon
      yaw_rad: 0.0  # rad, [-3.2, 3.2]: optical axis left of body x
      roll_rad: 0.0  # rad, [-1.5, 1.5]: roll about the optical axis
  sparse_stereo:
    build_polylines: true  # grow, match and fill polylines (II.C-II.E)
    keep_rough: false  # keep matches whose disparity is only the window's shift
    coarse_to_fine: false  # the paper's coarse grid as a prefilter: fine fields search only near its disparities
    coarse_diameter_px: 21  # px, [5.0, 101.0]: the prefilter's field diameter
    coarse_spacing_px: 16  # px, [1.0, 101.0]: the prefilter's grid spacing
    coarse_margin_px: 6.0  # px, [0.0, 256.0]: fine search reaches this far beyond the coarse neighbours' disparities
    threads: 1  # [1.0, 64.0]: bands of the grid matched in parallel
    raster: "points"  # points|polylines: what the disparity image holds
    raster_radius_px: 0  # px, [0.0, 20.0]: each point fills a (2 r + 1)^2 square
    features:
      diameter_px: 21  # px, [5.0, 101.0]: receptive field diameter D (paper: 21)
      spacing_px: 16  # px, [1.0, 101.0]: distance between field centres along a grid row (16 for D 21 is the paper's Fig. 2 density)
      grid: "hexagonal"  # hexagonal|rectangular: tiling of the fields
      min_contrast: 12.0  # grey levels, [0.0, 255.0]: edges weaker than this are no feature
      two_d_ratio: 0.5  # [0.0, 1.0]: a field is C (both orientations) when its weaker contrast is at least this share of the stronger
      max_offset_share: 0.6  # [0.1, 2.0]: an edge counts in a field only within this share of the spacing from the centre (avoids double lines)
      decimation: 2  # [1.0, 4.0]: fields of diameter D / n on the image reduced n times (the paper decimated its large filters for speed)
    matching:
      window_cols: 5  # fields, [1.0, 15.0]: window length along the epipolar line (the paper's 5 columns lie across its vertical one: sparse_match.hpp)
      window_rows: 3  # fields, [1.0, 15.0]: window height across the epipolar line (the paper's 3 lie along it)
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
      subpixel: "gradient"  # parabola|gradient: subpixel step: parabola through the correlation peak, or gradient (Gauss-Newton on the windows)
      side_windows: true  # also match windows either side of the edge; at a depth step keep the nearer side
      side_windows_reject: false  # drop a match whose side windows disagree
      side_shift_px: 2  # px, [0.0, 10.0]: at a depth step the point moves this far onto the nearer side
      uniqueness_margin: 0.0  # [0.0, 1.0]: drop a match when another correlation peak over the whole range comes this close (0: off)
    polylines:
      max_disparity_jump_px: 2.0  # px, [0.0, 100.0]: neighbouring fields whose known disparities differ by more do not join
      min_vertices: 2  # [1.0, 1000.0]: shorter chains are dropped
      simplify_tolerance_m: 0.02  # m, [0.0, 10.0]: drop vertex B when |AB| + |BC| - |AC| is below this
      merge_matched: true  # II.D: polylines of one view that one polyline of the other matches are combined where they continue each other
      readjust_tolerance_px: 0.0  # px, [0.0, 20.0]: II.D: a match off a polyline's main partner moves onto it where the partner has an edge this close to where the line's disparity puts it (0: off)
      reassemble: false  # II.D: split pieces that continue each other, with partners that agree, are rejoined
      join_gap_fields: 1  # fields, [0.0, 5.0]: merging and reassembly bridge this many missing fields
      join_unmatched_reach_fields: 0.0  # fields, [0.0, 10.0]: II.D: a polyline with no disparity takes that of a vertex this many grid spacings from its ends (0: off)
      smooth_radius_vertices: 1  # vertices, [0.0, 20.0]: II.E: the disparity along a polyline is the median over 2 r + 1 vertices (0: off)
  fovea:
    enabled: false  # in the loop: fine fields in the fovea, coarse ones elsewhere, both coarser at speed
    fovea_diameter_px: 9  # px, [5.0, 101.0]: receptive field diameter in the fovea
    fovea_spacing_px: 3  # px, [1.0, 101.0]: grid spacing in the fovea
    periphery_diameter_px: 21  # px, [5.0, 101.0]: field diameter outside the fovea
    periphery_spacing_px: 13  # px, [1.0, 101.0]: grid spacing outside the fovea
    fast_speed_mps: 6.0  # m/s, [0.0, 50.0]: at or above this speed both grids coarsen
    fast_fovea_diameter_px: 11  # px, [5.0, 101.0]: fovea field diameter at speed
    fast_fovea_spacing_px: 4  # px, [1.0, 101.0]: fovea grid spacing at speed
    fast_periphery_diameter_px: 31  # px, [5.0, 101.0]: periphery field diameter at speed
    fast_periphery_spacing_px: 19  # px, [1.0, 101.0]: periphery grid spacing at speed
    parallel: false  # fovea and periphery on two threads
    reaction_time_s: 0.3  # s, [0.0, 5.0]: stopping distance: time at speed before braking
    decel_mps2: 1.5  # m/s^2, [0.1, 10.0]: stopping distance: braking deceleration
    min_range_m: 3.0  # m, [0.5, 100.0]: the fovea's nearest ground range (or the stopping distance, if farther)
    depth_m: 12.0  # m, [1.0, 200.0]: the fovea reaches at least this far beyond its near edge
    look_ahead_s: 3.0  # s, [0.0, 20.0]: ... and at least this much travel at speed beyond it
    half_width_m: 3.0  # m, [0.5, 50.0]: the fovea's half width across the path
    height_m: 1.5  # m, [0.0, 10.0]: the fovea covers obstacles up to this height
  dense_stereo:
    cost: "zncc"  # sad|zncc: window comparison: sad (mean absolute difference) or zncc
    min_disparity_px: 0  # px, [0.0, 1024.0]: smallest disparity searched
    num_disparities: 64  # [2.0, 1024.0]: number of disparities searched
    window_px: 9  # px, [3.0, 51.0]: correlation window side (odd)
    texture_min_grey: 3.0  # grey, [0.0, 100.0]: windows with a grey-level standard deviation below this are bland and left unknown
    min_confidence: 0.02  # [0.0, 1.0]: matches whose confidence (best minus competing correlation peak) is below this are left unknown
    left_strip: true  # search the image's left strip over the disparities that fit there (else it stays unknown, as in StereoBM)
    lr_max_diff_px: 1  # px, [-1.0, 16.0]: left-right check tolerance; -1 disables it
    subpixel: true  # parabola fit through the correlation peak and its neighbours
  dense_detail:
    enabled: false  # dense stereo at 1 / coarse_factor of the resolution everywhere, at the full one in the fovea
    coarse_factor: 2  # [2.0, 4.0]: the coarse pass bins the pair by this (the output's resolution)
    margin_px: 2.0  # px, [0.0, 64.0]: the fine search reaches this far past the fovea's disparities (full-resolution pixels)
    reaction_time_s: 0.3  # s, [0.0, 5.0]: stopping distance: time at speed before braking
    decel_mps2: 1.5  # m/s^2, [0.1, 10.0]: stopping distance: braking deceleration
    min_range_m: 8.0  # m, [0.5, 100.0]: the fovea's nearest ground range (or the stopping distance, if farther)
    depth_m: 27.0  # m, [1.0, 200.0]: the fovea reaches at least this far beyond its near edge
    look_ahead_s: 3.0  # s, [0.0, 20.0]: ... and at least this much travel at speed beyond it
    half_width_m: 3.0  # m, [0.5, 50.0]: the fovea's half width across the path
    height_m: 1.5  # m, [0.0, 10.0]: the fovea covers obstacles up to this height
  contour:
    obstacle_height_m: 0.25  # m, [0.02, 3.0]: cutting surface above the ground: points higher than this are obstacles
    overhead_clearance_m: 2.0  # m, [0.1, 20.0]: cutting surface too high to hit: points above it are passed underneath
    obstacle_max_range_m: 20.0  # m, [1.0, 1000.0]: the obstacle volume ends at this horizontal range from the camera (farther points are not obstacles)
    range_band_m: 2.0  # m, [0.1, 100.0]: width of each band of the quantised range image
    range_band_count: 8  # [1.0, 32.0]: number of range bands (the last is open-ended)
    min_obstacle_extent_m: 0.15  # m, [0.0, 5.0]: a column's run of obstacle pixels spanning less than this height at its range is a mismatch (0: keep all)
  ground_follow:
    enabled: true  # fit the ground ahead in every frame and cut the obstacle surfaces along it
    min_range_m: 3.0  # m, [0.5, 100.0]: ground nearer than this is left out of the fit
    max_range_m: 20.0  # m, [1.0, 200.0]: ground farther than this is left out of the fit
    sample_points: 6000  # [100.0, 1000000.0]: pixels sampled per frame on a regular grid
    inlier_distance_m: 0.08  # m, [0.005, 1.0]: vertical distance to a plane that supports it
    iterations: 60  # [1.0, 10000.0]: RANSAC trials of three-point planes per frame
    min_inlier_fraction: 0.5  # [0.05, 1.0]: the plane must hold this share of the candidates (else the frame keeps the vehicle's plane)
    min_points: 300  # [3.0, 10000000.0]: candidate ground points needed for a fit
    max_height_change_m: 0.3  # m, [0.0, 5.0]: a fitted plane more than this above or below the vehicle's, under the vehicle, is refused
    max_slope_change: 0.15  # m/m, [0.0, 1.0]: a fitted plane whose slope along or across the vehicle differs more than this is refused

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
  gps_localization:
    heading_min_speed_mps: 1.0  # m/s, [0.0, 10.0]: GPS track corrects the heading only above this speed; below it the heading is held
    max_speed_mps: 30.0  # m/s, [1.0, 200.0]: a fix jump implying more is rejected
    jump_margin_m: 3.0  # m, [0.0, 100.0]: jumps shorter than this are never rejected
    reinit_after_rejections: 5  # fixes, [1.0, 1000.0]: consecutive rejected fixes after which the filter restarts at the fix
    gps_timeout_s: 1.0  # s, [0.05, 60.0]: no accepted fix for longer is GPS lost
    gps_stale_s: 0.35  # s, [0.05, 60.0]: no accepted fix for longer is degraded
    odometry_timeout_s: 0.5  # s, [0.01, 10.0]: older odometry is not used
    wheelbase_m: 1.25  # m, [0.3, 10.0]: axle distance for the bicycle model
    uere_m: 1.5  # m, [0.01, 50.0]: user equivalent range error; sigma = uere * HDOP
    min_position_sigma_m: 0.3  # m, [0.001, 50.0]: smallest fix sigma
    track_sigma_rad: 0.08  # rad, [0.001, 3.0]: GPS course noise
    gps_speed_sigma_mps: 0.3  # m/s, [0.001, 10.0]: GPS speed noise
    wheel_speed_sigma_mps: 0.1  # m/s, [0.001, 10.0]: wheel speed noise
    accel_sigma_mps2: 2.0  # m/s^2, [0.01, 50.0]: process noise on speed
    yaw_rate_sigma_radps: 0.2  # rad/s, [0.001, 10.0]: process noise on heading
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
      miss_decrement: 0.3  # [0.0, 1.0]: certainty a frame removes from a cell that its ground pixels' sight lines cross (once, however many cross it)
      hit_guard_cells: 1  # cells, [0.0, 4.0]: cells this close (Chebyshev distance) to a cell hit in a frame are not cleared by that frame
      ground_stride_px: 4  # px, [1.0, 64.0]: ground pixels are sampled every this many pixels
      min_pixels_per_hit: 4  # px, [1.0, 10000.0]: obstacle pixels a cell must receive in one frame to count as hit (isolated mismatches do not)
      max_range_m: 25.0  # m, [1.0, 200.0]: obstacle cells farther than this are not entered
      active_radius_m: 10.0  # m, [1.0, 100.0]: cells within this distance make the polar histogram
      min_certainty: 0.6  # [0.0, 1.0]: cells below this certainty are not obstacles
    speed:
      max_speed_mps: 6.0  # m/s, [0.1, 30.0]: highest speed the selector commands
      brake_decel_mps2: 1.5  # m/s^2, [0.1, 10.0]: braking used to stop before an obstacle
      standoff_m: 2.0  # m, [0.0, 20.0]: distance kept from the nearest obstacle in the chosen direction
      lateral_accel_mps2: 2.0  # m/s^2, [0.1, 10.0]: lateral acceleration allowed in turns
      turn_lookahead_m: 6.0  # m, [0.5, 50.0]: distance over which a heading change is made
      narrow_valley_fraction: 0.4  # [0.0, 1.0]: speed fraction in the narrowest valley (1 in a wide one)
    planner:
      state_space: "dubins"  # dubins|reeds_shepp: car-like curves: dubins (forward only) or reeds_shepp (may reverse)
      planner: "rrtstar"  # rrtstar|bitstar: asymptotically optimal planner
      time_budget_s: 0.1  # s, [0.005, 10.0]: planning time per call
      turning_radius_m: 4.0  # m, [0.5, 50.0]: turning radius of the curves (above the vehicle's tightest, for tracking headroom)
      planning_radius_m: 16.0  # m, [2.0, 100.0]: half-side of the planning window around the vehicle
      goal_tolerance_m: 1.5  # m, [0.1, 20.0]: a path ends within this distance of the goal
      clearance_m: 0.9  # m, [0.0, 10.0]: least distance from the path to an occupied cell
      body_front_m: 1.65  # m, [0.0, 10.0]: the clearance is kept along the body axis from the rear axle to this far ahead (the vehicle's front; 0: the rear axle alone)
      raster_cell_m: 0.25  # m, [0.05, 2.0]: resolution of the validity raster
      max_edge_m: 20.0  # m, [0.5, 200.0]: RRT*'s longest tree edge (long edges find a narrow gap sooner in a 100 ms budget)
      max_iterations: 300  # [10.0, 1000000.0]: planner iterations per call (reproducible; the time budget bounds them on a slow computer)
      goal_bias: 0.05  # [0.0, 1.0]: share of the samples drawn at the goal point
      path_step_m: 0.5  # m, [0.05, 5.0]: spacing of the returned path's poses
  vfh_image:
    sectors: 720  # [36.0, 4320.0]: polar sectors over 360 degrees for a single image
    threshold_low_px: 400.0  # px, [0.0, 1000000000.0]: hysteresis: a sector below this summed disparity is free
    threshold_high_px: 1000.0  # px, [0.0, 1000000000.0]: hysteresis: a sector above this summed disparity is blocked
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
  autopilot:
    perception: "dense"  # dense|sparse|none: stereo matcher of the obstacle pipeline
    heading_unknown_speed_mps: 1.5  # m/s, [0.3, 5.0]: crawl speed, straight ahead, until the GPS track gives a heading
  supervisor:
    gps_deadline_s: 0.5  # s, [0.05, 10.0]: no GPS fix with a position for longer: controlled stop
    camera_deadline_s: 0.6  # s, [0.05, 10.0]: no good camera frame for longer: controlled stop (when perception uses a camera)
    camera_degraded_s: 0.25  # s, [0.05, 10.0]: no good camera frame for longer: degraded (slow)
    can_deadline_s: 0.2  # s, [0.02, 5.0]: no ActuatorFeedback from the ECU for longer: controlled stop
    estop_deadline_s: 0.5  # s, [0.05, 10.0]: no e-stop receiver report for longer: controlled stop
    watch_camera: true  # watch the camera when the autopilot's perception uses one
    gps_max_hdop: 4.0  # [0.5, 50.0]: a higher HDOP is poor GPS quality: degraded
    gps_min_satellites: 5  # [0.0, 64.0]: fewer satellites used is poor GPS quality: degraded
    gps_jump_rejections: 1  # fixes, [1.0, 100.0]: fixes in a row that localization rejected (or a restart at a fix) that make a GPS position jump; fewer are an outlier
    gps_jump_hold_s: 1.0  # s, [0.0, 60.0]: a GPS position jump stops the vehicle this long
    degraded_speed_mps: 1.5  # m/s, [0.2, 10.0]: speed cap while degraded
    stop_decel_mps2: 2.0  # m/s^2, [0.2, 8.0]: deceleration limit of the controlled stop's speed ramp
    stopped_speed_mps: 0.1  # m/s, [0.01, 1.0]: at or below this speed the vehicle stands
    stop_brake: 0.4  # fraction, [0.0, 1.0]: brake held while stopped or disabled
    recover_s: 1.0  # s, [0.0, 60.0]: no stop condition for this long before driving resumes
    stop_margin_s: 1.0  # s, [0.0, 10.0]: allowance for actuator lag in the deadline of a controlled stop (speed / decel + margin)
    black_mean_max: 10.0  # grey levels, [0.0, 255.0]: a camera frame whose mean grey level is at most this is black

drive:
  route: "routes/site_visit.rddf"  # RDDF route driven, relative to the project (--route overrides)
  control_rate_hz: 20.0  # Hz, [5.0, 100.0]: the autopilot's control cycle
  status_period_s: 1.0  # s, [0.0, 60.0]: a status line on stderr this often (0: none)
  stop_timeout_s: 15.0  # s, [1.0, 120.0]: after Ctrl-C, exit once stopped or this long after
  standing_speed_mps: 0.05  # m/s, [0.0, 1.0]: wheel speed at which the vehicle stands
  stood_for_good_s: 2.0  # s, [0.0, 60.0]: stopped for good (e-stop DISABLE) and standing this long ends the run

telemetry:
  camera_format: "png"  # png|jpeg: how camera frames travel: png (lossless) or jpeg (smaller, for a remote view)
  jpeg_quality: 85  # [10.0, 100.0]: JPEG quality of camera frames (camera_format jpeg)
  disparity_max_px: 64.0  # px, [1.0, 1024.0]: disparity drawn at the top of the false-colour scale
  grid_period_s: 0.5  # s, [0.05, 60.0]: the obstacle grid is published this often
  grid_radius_m: 20.0  # m, [2.0, 100.0]: half the side of the published grid, around the vehicle
  track_period_s: 1.0  # s, [0.1, 60.0]: the estimated track (GeoJSON) is published this often
  track_spacing_m: 0.25  # m, [0.01, 10.0]: a track point each time the estimate moved this far
  image_queue: 2  # [1.0, 64.0]: frames waiting for the image encoder on the vehicle; more are dropped
  mcap:
    chunk_size_kib: 1024  # KiB, [16.0, 65536.0]: an MCAP chunk is closed once its records reach this size
  view:
    max_queued_kib: 8192  # KiB, [64.0, 1048576.0]: messages waiting for one viewer; a message that does not fit is dropped (the stack never waits)
    max_message_kib: 64  # KiB, [1.0, 16384.0]: a viewer's message larger than this disconnects it
    max_messages_per_s: 200  # 1/s, [1.0, 100000.0]: a viewer sending more messages a second is disconnected
    send_buffer_kib: 256  # KiB, [16.0, 65536.0]: the socket's send buffer to each viewer
    idle_timeout_s: 30.0  # s, [1.0, 3600.0]: a viewer that neither sends nor answers pings for this long is disconnected

record:
  flush_period_s: 0.5  # s, [0.0, 1.0]: a log's streams are written out together at least this often (at a cycle's end); a crash loses at most this much of the log
  sync: true  # each write-out of a log is synced to the disk (survives a power cut, not only a crash)

limits:
  max_image_pixels: 100000000  # px, [1.0, 1000000000.0]: largest image read (width x height), refused from its header before it is decoded
  max_route_waypoints: 1000000  # waypoints, [2.0, 100000000.0]: longest route read (RDDF lines), refused before it is parsed
  max_config_bytes: 4194304  # bytes, [1024.0, 1000000000.0]: largest configuration file, refused before it is parsed (files are read under the default)
  max_config_depth: 32  # levels, [2.0, 400.0]: deepest nesting of maps and lists in a configuration file (files are read under the default)

sim:
  vehicle:
    wheelbase_m: 1.3  # m, [0.5, 5.0]: front to rear axle
    max_steering_angle_rad: 0.52  # rad, [0.1, 0.8]: front wheel angle limit
    steering_rate_radps: 0.8  # rad/s, [0.05, 5.0]: steering actuator slew rate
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
  site_visit:
    physics_dt_s: 0.005  # s, [0.0005, 0.02]: integration step of the plant and the ECU
    control_rate_hz: 20.0  # Hz, [1.0, 200.0]: the autopilot's cycle
    camera_rate_hz: 10.0  # Hz, [0.5, 60.0]: stereo frames rendered per second
    time_limit_s: 0.0  # s, [0.0, 1000000.0]: 0: three times the profile's time plus 60 s
    stand_limit_s: 0.0  # s, [0.0, 1000000.0]: a trial whose vehicle has stood this long, with no injected fault in force, ends there (0: it runs to the time limit)
    antenna_height_m: 1.6  # m, [0.0, 5.0]: GPS antenna above the ground
    camera_scale: 0.5  # [0.1, 1.0]: trials render sim.camera at this fraction of its resolution and focal length (quick trials)
    obstacles:
      cans: 2  # [0.0, 20.0]: trash cans placed at seeded random positions
      first_station_m: 40.0  # m, [0.0, 1000000.0]: no can before this station
      last_margin_m: 30.0  # m, [0.0, 1000000.0]: no can within this distance of the finish
      min_separation_m: 30.0  # m, [0.0, 10000.0]: along-route distance between cans
      edge_margin_m: 0.3  # m, [0.0, 10.0]: a can stands at least this far inside the corridor
      min_gap_m: 2.2  # m, [0.5, 20.0]: corridor left on the wider side of each can
    footprint:
      rear_m: 0.35  # m, [0.0, 5.0]: footprint behind the rear axle
      front_m: 1.65  # m, [0.1, 10.0]: footprint ahead of the rear axle
      half_width_m: 0.6  # m, [0.1, 3.0]: half the vehicle's width
    course:
      rocks: 0  # [0.0, 20.0]: rocks to steer around (0.25 to 0.45 m radius, 0.25 to 0.5 m tall), passable as the cans
      posts: 0  # [0.0, 20.0]: lone posts (0.12 m across, 1.2 to 1.6 m tall) inside the corridor, passable as the cans
      gate: false  # a gate across the route: two posts in a fence line that reaches past the corridor's edges
      gate_gap_m: 3.0  # m, [1.0, 10.0]: between the gate posts' surfaces; at least the footprint's width plus 0.2 m each side
      fence_post_spacing_m: 1.0  # m, [0.3, 5.0]: the gate's fence posts, centre to centre
      flat_rocks: 0  # [0.0, 40.0]: flat rocks the vehicle drives over (traversable: no collision is counted), anywhere in the corridor
      flat_rock_height_m: 0.08  # m, [0.01, 0.2]: the flat rocks' height above the ground
      shade_poles: 0  # [0.0, 20.0]: tall poles outside the corridor on the sun's side, as tall as their shadows need to cross the route
      grass_bands: 0  # [0.0, 10.0]: bands of tall grass across the whole corridor, on straight stretches: the vehicle must drive through
      grass_depth_min_m: 2.0  # m, [0.5, 20.0]: a grass band's least extent along the route
      grass_depth_max_m: 4.0  # m, [0.5, 20.0]: a grass band's greatest extent along the route
      grass_height_min_m: 0.3  # m, [0.05, 1.5]: the lowest grass drawn
      grass_height_max_m: 0.6  # m, [0.05, 1.5]: the tallest grass drawn
      bushes: 0  # [0.0, 20.0]: bushes to steer around (0.3 to 0.6 m radius, 0.6 to 1.2 m tall), passable as the cans
      spacing_m: 12.0  # m, [0.0, 1000.0]: along-route distance between any two of the cans, rocks, posts, bushes, the gate and the grass bands
      draw_sun: false  # draw the sun per trial: azimuth anywhere, elevation in [min, max]
      sun_elevation_min_rad: 0.15  # rad, [0.05, 1.5707963267948966]: lowest sun drawn
      sun_elevation_max_rad: 1.2  # rad, [0.05, 1.5707963267948966]: highest sun drawn
      draw_ground: false  # draw the ground's albedo and texture contrast per trial (gravel, dust)
      ground_albedo_min: 0.2  # [0.02, 0.95]: darkest ground drawn
      ground_albedo_max: 0.45  # [0.02, 0.95]: brightest ground drawn
      ground_contrast_min: 0.08  # [0.0, 1.5]: least texture contrast drawn (dust)
      ground_contrast_max: 0.3  # [0.0, 1.5]: most texture contrast drawn
      draw_can_albedo: false  # draw each can's body albedo per trial (cans of other colours)
      can_albedo_min: 0.05  # [0.02, 0.95]: darkest can drawn
      can_albedo_max: 0.6  # [0.02, 0.95]: brightest can drawn
    raw_frame:
      enabled: true  # the stack gets the raw mirror-box frame (optics drawn per trial) through a calibrated rig, not the ideal views (mirror-box layout, a stack with a camera)
      k1_max: 0.15  # [0.0, 0.5]: largest barrel distortion drawn: k1 in [-k1_max, -k1_max / 3]
      k2_max: 0.05  # [0.0, 0.2]: k2 drawn in [0, k2_max]
      tangential_max: 0.001  # [0.0, 0.01]: p1 and p2 drawn in [-tangential_max, tangential_max]
      tilt_max_deg: 0.3  # deg, [0.0, 2.0]: each virtual camera's rotation about x, y and z drawn in [-tilt_max_deg, tilt_max_deg]
      boards: 15  # [5.0, 100.0]: chessboard frames rendered to calibrate each trial's rig
      rig_file: ""  # mirror-box rig for the trial's resolution to use instead of calibrating (empty: calibrate)
      ground_calibration: true  # the stack's camera pitch, roll and height from the ground plane seen through the rig on flat ground (else the configured mount)
      ground:
        min_range_m: 3.0  # m, [0.5, 100.0]: ground points nearer than this are left out of the fit
        max_range_m: 25.0  # m, [1.0, 200.0]: ground points farther than this are left out of the fit
        inlier_distance_m: 0.05  # m, [0.005, 1.0]: a point this near a candidate plane supports it
        iterations: 300  # [10.0, 100000.0]: RANSAC trials of three-point planes
        min_inlier_fraction: 0.6  # [0.05, 1.0]: the plane must hold this share of the candidate points (else the ground is not flat and clear)
        min_points: 500  # [3.0, 10000000.0]: candidate ground points needed for a fit
  gps_emulator:
    protocol: "navcom"  # navcom|nmea: what the emulated receiver speaks
    rate_hz: 10.0  # Hz, [5.0, 20.0]: epochs per second
    position_noise_m: 0.12  # m, [0.0, 100.0]: 1-sigma horizontal position error per axis (a wandering bias when position_noise_correlation_s > 0)
    position_noise_correlation_s: 60.0  # s, [0.0, 3600.0]: time constant of the position error (first-order Gauss-Markov); 0: independent per epoch
    position_jitter_m: 0.03  # m, [0.0, 100.0]: 1-sigma independent per-epoch noise per axis, on top
    height_noise_m: 0.2  # m, [0.0, 100.0]: 1-sigma vertical noise
    velocity_noise_mps: 0.02  # m/s, [0.0, 10.0]: 1-sigma noise per velocity component
    multipath_probability_per_s: 0.0033333333333333335  # 1/s, [0.0, 10.0]: rate at which multipath jumps begin (a reflected signal pulls the solution aside)
    multipath_jump_m: 0.5  # m, [0.0, 100.0]: size of a multipath jump, in a random horizontal direction (uniform in 0.5 to 1 times this)
    multipath_duration_s: 3.0  # s, [0.0, 600.0]: how long a multipath jump lasts
    dropout_probability: 0.005  # [0.0, 1.0]: probability an epoch is not sent
    no_fix_probability_per_s: 0.0  # 1/s, [0.0, 10.0]: rate at which no-fix spells begin
    no_fix_duration_s: 2.0  # s, [0.0, 600.0]: length of a no-fix spell
    corrupt_byte_probability: 0.0  # [0.0, 1.0]: probability that a byte sent has one bit flipped
    start_utc_s: 1750000000.0  # s, [315964800.0, 4102444800.0]: UTC (Unix seconds) at simulation time 0
    geoid_separation_m: -30.0  # m, [-120.0, 120.0]: ellipsoid height minus MSL altitude
    hdop: 0.9  # [0.5, 50.0]: horizontal dilution of precision reported
    satellites: 10  # [0.0, 64.0]: satellites used, reported
    differential: true  # report a DGPS solution
    seed: 1  # [0.0, 2147483647.0]: random seed for noise and faults
    navcom:
      velocity_lsb_mps: 0.1  # m/s, [0.0001, 1.0]: velocity scale of the 0xB1 PVT block (gpsd: 0.1; before 2019: 2^-10)
      max_frame_bytes: 2048  # bytes, [16.0, 65539.0]: longest NCT frame accepted; a longer length field is garbage
      output_interval_s: 0.0  # s, [0.0, 819.0]: PVT and channel-status interval requested at start-up: 0 (on every new solution), 0.02, 0.04, 0.1, 0.2, 0.5 (the receiver's 50 to 2 Hz) or 1 to 819 in tenths
  actuator_ecu:
    command_timeout_s: 0.2  # s, [0.01, 5.0]: a steering/throttle/brake command older than this is stale
    heartbeat_timeout_s: 0.2  # s, [0.01, 5.0]: longest gap between the computer's heartbeats
    estop_timeout_s: 0.5  # s, [0.05, 10.0]: longest gap between e-stop receiver reports
    feedback_period_s: 0.02  # s, [0.001, 1.0]: ActuatorFeedback and WheelSpeed period
    fault_brake: 1.0  # fraction, [0.0, 1.0]: brake applied on a fault or DISABLE
    hold_brake: 0.6  # fraction, [0.0, 1.0]: brake held in standby and PAUSE
    steering_limit_rad: 0.6  # rad, [0.05, 1.0]: mechanical steering stop
    steering_time_constant_s: 0.08  # s, [0.001, 2.0]: steering actuator time constant
    steering_rate_max_radps: 1.2  # rad/s, [0.01, 20.0]: steering actuator speed limit
    throttle_time_constant_s: 0.05  # s, [0.001, 2.0]: throttle servo time constant
    throttle_rate_max_per_s: 4.0  # 1/s, [0.01, 100.0]: throttle servo speed limit, travel per second
    brake_time_constant_s: 0.05  # s, [0.001, 2.0]: brake actuator time constant
    brake_rate_max_per_s: 6.0  # 1/s, [0.01, 100.0]: brake actuator speed limit, force fraction per second
    steering_delay_s: 0.04  # s, [0.0, 1.0]: dead time from a steering command's arrival to the actuator's response (the ECU's loop and the motor drive)
    steering_backlash_rad: 0.01  # rad, [0.0, 0.2]: play in the linkage between the steering actuator and the wheels (total, both ways)
    wheel_speed_noise_mps: 0.03  # m/s, [0.0, 5.0]: 1-sigma noise of each wheel-speed report
    wheel_speed_resolution_mps: 0.02  # m/s, [0.0, 5.0]: wheel-speed sensor resolution: reports are whole multiples of it (0: continuous)
    wheel_slip_at_full_throttle: 0.05  # fraction, [0.0, 1.0]: wheels turn this much faster than the ground goes at full throttle (proportional below)
    wheel_slip_at_full_brake: 0.1  # fraction, [0.0, 1.0]: wheels turn this much slower than the ground goes at full brake (proportional below)
    seed: 1  # [0.0, 2147483647.0]: random seed of the wheel-speed noise
  camera:
    layout: "mirror_box"  # mirror_box|pair: mirror_box: one frame, upper/lower views; pair: two cameras
    width_px: 1280  # px, [16.0, 8192.0]: sensor frame width (each camera for a pair)
    height_px: 1024  # px, [16.0, 8192.0]: sensor frame height (even for the mirror box; each camera for a pair)
    focal_px: 1100.0  # px, [10.0, 20000.0]: focal length of each (virtual) view
    baseline_m: 0.3  # m, [0.01, 5.0]: distance between the two (virtual) cameras' centres
    exposure_ev: 0.0  # EV, [-8.0, 8.0]: exposure in stops relative to lit ground at exposure_target_dn
    exposure_target_dn: 110.0  # DN, [1.0, 255.0]: grey level of sunlit ground of mean albedo at 0 EV
    read_noise_dn: 1.0  # DN, [0.0, 50.0]: Gaussian read noise (std)
    full_well_e: 9000.0  # e-, [0.0, 10000000.0]: electrons at full scale, for photon shot noise (0 = none)
    seed: 1  # [0.0, 2147483647.0]: sensor noise seed
    threads: 1  # [1.0, 256.0]: render threads
    mount:
      x_m: 1.0  # m, [-5.0, 5.0]: reference camera forward of the body origin (rear axle)
      y_m: 0.0  # m, [-3.0, 3.0]: reference camera left of the body origin
      height_m: 1.5  # m, [0.1, 5.0]: reference camera above the ground
      pitch_rad: 0.15  # rad, [-1.0, 1.0]: optical axis below the horizon (positive looks down)
      yaw_rad: 0.0  # rad, [-3.2, 3.2]: optical axis left of body x
      roll_rad: 0.0  # rad, [-1.0, 1.0]: rotation about the optical axis
    optics:
      k1: 0.0  # [-1.0, 1.0]: radial distortion r^2 coefficient of each half-view (OpenCV k1; 0 = none)
      k2: 0.0  # [-1.0, 1.0]: radial distortion r^4 coefficient (OpenCV k2)
      p1: 0.0  # [-0.05, 0.05]: tangential distortion (OpenCV p1)
      p2: 0.0  # [-0.05, 0.05]: tangential distortion (OpenCV p2)
      upper_rx_deg: 0.0  # deg, [-5.0, 5.0]: upper virtual camera rotated about its x (right) axis by a mirror error (+ looks up)
      upper_ry_deg: 0.0  # deg, [-5.0, 5.0]: upper virtual camera rotated about its y (down) axis (+ looks right)
      upper_rz_deg: 0.0  # deg, [-5.0, 5.0]: upper virtual camera rotated about its optical axis
      lower_rx_deg: 0.0  # deg, [-5.0, 5.0]: lower virtual camera rotated about its x (right) axis (+ looks up)
      lower_ry_deg: 0.0  # deg, [-5.0, 5.0]: lower virtual camera rotated about its y (down) axis (+ looks right)
      lower_rz_deg: 0.0  # deg, [-5.0, 5.0]: lower virtual camera rotated about its optical axis
  world:
    sun_azimuth_rad: 2.4  # rad, [-6.283185307179586, 6.283185307179586]: direction towards the sun in plan, CCW from east
    sun_elevation_rad: 0.75  # rad, [0.0, 1.5707963267948966]: sun above the horizon; low sun casts long shadows
    ambient: 0.3  # [0.0, 2.0]: sky light relative to direct sun at normal incidence
    sky_radiance: 0.55  # [0.0, 5.0]: brightness of the sky (white in full sun = 1 + ambient)
    visibility_m: 400.0  # m, [10.0, 10000.0]: rays beyond this see the sky (no disparity)
    terrain:
      base_height_m: 0.0  # m, [-1000.0, 9000.0]: ground height at the ENU origin
      grade_east: 0.0  # m/m, [-0.3, 0.3]: constant slope dz/dx of the ground
      grade_north: 0.0  # m/m, [-0.3, 0.3]: constant slope dz/dy of the ground
      undulation_m: 0.0  # m, [0.0, 2.0]: amplitude of gentle rolling hills (0 = plane)
      undulation_wavelength_m: 40.0  # m, [5.0, 1000.0]: horizontal scale of the rolling hills
      albedo: 0.3  # [0.02, 0.95]: mean diffuse reflectance of the ground
      texture_contrast: 0.3  # [0.0, 1.5]: standard deviation of log-albedo of the ground texture (all scales together)
      texture_seed: 7  # [0.0, 1000000.0]: seed of the ground texture
  table2:
    camera_scale: 1.0  # [0.1, 1.0]: render sim.camera at this fraction of its resolution and focal length (1 = the full sensor)
    lateral_offset_m: 1.0  # m, [0.0, 5.0]: can 1 stands this far left of the camera's optical axis, can 2 as far right
    place_by_depth: true  # move each can along the axis until the median true depth of its visible pixels is the true range
    search_margin: 1.25  # [0.0, 4.0]: widen the matcher's disparity search to this times the nearest can's disparity (0: as configured)
    frame_index: 0  # [0.0, 1000000.0]: selects the sensor noise of the rendered pictures
  bench:
    physics_dt_s: 0.005  # s, [0.0005, 0.05]: plant, ECU and receiver substep
    estop_period_s: 0.1  # s, [0.01, 1.0]: period of the e-stop receiver's EstopStatus
    gps_baud: 115200  # bit/s, [4800.0, 115200.0]: GPS baud written into drive's gps.serial (a pty has none)
    can_bitrate_bps: 500000  # bit/s, [10000.0, 1000000.0]: CAN bitrate written into drive's can.bus
    max_lag_s: 0.5  # s, [0.01, 10.0]: a world further behind the clock skips ahead instead of catching up
    end_tolerance_m: 3.0  # m, [0.1, 50.0]: reached the end: this close to the route's last station
    standing_speed_mps: 0.05  # m/s, [0.0, 1.0]: standing: slower than this
    track_period_s: 0.1  # s, [0.01, 10.0]: period of the truth samples in track.csv
  faults: []  # a list: injected faults, each TYPE@AT[+DURATION][:VALUE] (sim/faults.hpp); --faults replaces them
