%YAML:1.0
---
# Two-camera rig calibrated by `sleipnir stereo calibrate --pairs ../shared/data/calib/chessboard_pairs`
# (OpenCV sample chessboards, 13 pairs, 9 x 6 inner corners, 25 mm squares). Read by perception::StereoRig::load.
rig: two_cameras
left_image_width: 640
left_image_height: 480
left_camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.3609910458731167e+02, 0., 3.4237227784077868e+02, 0.,
       5.3609910458731167e+02, 2.3558987561108515e+02, 0., 0., 1. ]
left_distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.6537595842319722e-01, -4.5167930160099325e-02,
       1.8183305021332943e-03, -2.9234709869802738e-04,
       2.5029633328453327e-01 ]
right_image_width: 640
right_image_height: 480
right_camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.4163899808809288e+02, 0., 3.2728400533521329e+02, 0.,
       5.4163899808809288e+02, 2.4707029378868444e+02, 0., 0., 1. ]
right_distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -2.8104547037931915e-01, 9.9070724408787517e-02,
       -5.6275663943309868e-04, 6.4250787422494922e-04,
       -1.8065295458444715e-02 ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.9997744279287182e-01, 4.1399111292979305e-03,
       5.2891437180450545e-03, -4.1380203552704711e-03,
       9.9999137050628728e-01, -3.6837548316186273e-04,
       -5.2906231171750999e-03, 3.4648058927251319e-04,
       9.9998594453033851e-01 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -8.3573687920284606e-02, 1.0299850864793204e-03,
       1.3172531233664160e-03 ]
