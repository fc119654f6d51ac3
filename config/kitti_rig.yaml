# An approximate rig for the KITTI 2015 colour pair in ../shared/data/stereo/kitti2015_000000: KITTI's
# usual published values (P2/P3 of the 2011_09_26 recordings: fx 721.5377 px, principal point
# 609.5593, 172.854 px, baseline 0.5327 m). The frame's own calibration file is not in the data, so
# the values are approximate. The camera is about 1.65 m above the road and looks level.
#   sleipnir vfh --disparity ../shared/data/stereo/kitti2015_000000/disp_gt.png --rig config/kitti_rig.yaml --viz kitti.png
rig:
  stereo:
    width_px: 1242
    height_px: 375
    fx_px: 721.5377
    fy_px: 721.5377
    cx_px: 609.5593
    cy_px: 172.854
    baseline_m: 0.5327
  mount:
    x_m: 1.0
    y_m: 0.0
    height_m: 1.65
    pitch_rad: 0.0
    yaw_rad: 0.0
    roll_rad: 0.0
