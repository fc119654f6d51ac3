# The simulated world and the vehicle's stereo camera (sim/world.hpp, sim/stereo_renderer.hpp).
# Every key is optional: a missing key takes the default shown here (`sleipnir config` lists them
# with units and ranges). Read by `sleipnir render --config config/sim_render.yaml`.
sim:
  camera:
    # mirror_box: the paper's single 1280 x 1024 camera behind a mirror box. Rows [0, H/2) hold the
    # upper virtual camera's view, rows [H/2, H) the lower one's, both mirrored left-right, the lower
    # one also upside down; the rectified pair is the transpose of each unmirrored view, so disparity
    # runs along rows. pair: two cameras side by side, each width_px x height_px.
    layout: mirror_box
    width_px: 1280            # px, sensor frame (each camera for a pair)
    height_px: 1024           # px, even for the mirror box
    focal_px: 1100.0          # px, each (virtual) view: about 60 degrees across 1280 px
    baseline_m: 0.30          # m between the virtual cameras: d = 16.5 px at 20 m, 99 px at 3.4 m
    mount:                    # the reference camera (left, or upper virtual) in the body frame
      x_m: 1.0                # m forward of the rear axle
      y_m: 0.0                # m left
      height_m: 1.5           # m above the ground
      pitch_rad: 0.15         # rad below the horizon
      yaw_rad: 0.0            # rad left of straight ahead
      roll_rad: 0.0           # rad about the optical axis
    exposure_ev: 0.0          # stops; 0 puts sunlit ground of mean albedo at exposure_target_dn
    exposure_target_dn: 110.0 # DN
    read_noise_dn: 1.0        # DN, Gaussian read noise (std)
    full_well_e: 9000.0       # electrons at 255 DN, for photon shot noise (0 = off)
    seed: 1                   # sensor noise seed; a frame depends on it and the frame index only
    threads: 1                # render threads (results do not depend on it)
  world:
    sun_azimuth_rad: 2.4      # rad, towards the sun in plan, CCW from east (2.4: north-west)
    sun_elevation_rad: 0.75   # rad above the horizon; 0.2 gives the long "deep shadow" cases
    ambient: 0.3              # sky light relative to direct sun: shadows keep ambient / (ambient + sin(elevation))
    sky_radiance: 0.55        # sky brightness (white in full sun = 1 + ambient)
    visibility_m: 400.0       # m; rays further see the sky (NaN disparity)
    terrain:
      base_height_m: 0.0      # m at the ENU origin
      grade_east: 0.0         # m/m, constant slope
      grade_north: 0.0        # m/m
      undulation_m: 0.0       # m, gentle rolling hills (0 = plane; rendering is slower with hills)
      undulation_wavelength_m: 40.0
      albedo: 0.30            # mean reflectance of the dirt
      texture_contrast: 0.3   # std of log-albedo over grit (4 mm) to patches (64 m)
      texture_seed: 7
