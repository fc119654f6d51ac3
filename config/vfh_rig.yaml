# The stereo rig `sleipnir vfh --rig` builds its cutting-surface tables for: the rectified pair's
# geometry and the reference camera's mounting on the ATV (body frame: x forward, y left, z up,
# origin on the ground below the rear axle centre). About 70 degrees across, as the paper's camera.
rig:
  stereo:
    width_px: 640      # px, rectified image width
    height_px: 480     # px, rectified image height
    fx_px: 460.0       # px, focal length along rows (the disparity direction)
    fy_px: 460.0       # px
    cx_px: 319.5       # px, principal point
    cy_px: 239.5       # px
    baseline_m: 0.3    # m, right camera along +x of the left
  mount:
    x_m: 1.0           # m, forward of the rear axle
    y_m: 0.0           # m, left of the centre line
    height_m: 1.5      # m, above the ground
    pitch_rad: 0.15    # rad, optical axis below the horizon (positive looks down)
    yaw_rad: 0.0       # rad, left of body x
    roll_rad: 0.0      # rad
