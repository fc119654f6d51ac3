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
  camera:  # the vehicle's stereo camera in simulation (sim/stereo_renderer.hpp; the mirror-box layout is spelled out there)
    layout: mirror_box  # mirror_box|pair: mirror_box: one frame, upper/lower views; pair: two cameras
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
    mount:  # the reference camera (left, or the upper virtual camera) in the body frame
      x_m: 1.0  # m, [-5.0, 5.0]: reference camera forward of the body origin (rear axle)
      y_m: 0.0  # m, [-3.0, 3.0]: reference camera left of the body origin
      height_m: 1.5  # m, [0.1, 5.0]: reference camera above the ground
      pitch_rad: 0.15  # rad, [-1.0, 1.0]: optical axis below the horizon (positive looks down)
      yaw_rad: 0.0  # rad, [-3.2, 3.2]: optical axis left of body x
      roll_rad: 0.0  # rad, [-1.0, 1.0]: rotation about the optical axis
  world:  # the simulated world: sun, sky and ground (sim/world.hpp); obstacles come from the scenario or a scene file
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
