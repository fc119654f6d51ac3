# `sleipnir sim table2`: the paper's Table 2 (Folsom 2007, sec. III) reproduced in simulation.
# The camera (sim.camera), the world (sim.world), the matcher (control.autopilot.perception; "none"
# runs dense) and its options (perception.dense_stereo / perception.sparse_stereo) are the stack's,
# from the --config file (default config/sleipnir.yaml); this section, read from the same file, sets
# the layout of the pictures. Give this file as --config to change it (the other sections then take
# their defaults in code). Each value: unit, [allowed range]: meaning. `sleipnir config` lists them all.

sim:
  table2:
    camera_scale: 1.0        # [0.1, 1]: render sim.camera at this fraction of its resolution and focal length (1 = the full 1280 x 1024 sensor)
    lateral_offset_m: 1.0    # m, [0, 5]: can 1 stands this far left of the camera's optical axis, can 2 as far right (the paper gives no placement)
    place_by_depth: true     # move each can along the axis until the median true depth Z of its visible pixels is the true range (a tape measure to the can)
    search_margin: 1.25      # [0, 4]: widen the matcher's disparity search to this times the nearest can's disparity (0: as configured; the shipped search is sized for the half-scale trial camera)
    frame_index: 0           # [0, 1000000]: selects the sensor noise of the rendered pictures
