# Sparse non-pixel stereo (Folsom 2007): the `accurate` preset of `sleipnir stereo`, which is the
# paper's method with the past-the-paper settings turned on. Give this file to
# `sleipnir stereo --config config/stereo.yaml`; its section is applied over the chosen --preset.
# The paper's own configuration (--preset paper) is the defaults in code: D = 21, spacing 16,
# decimated 2x, no refinement. Each value: unit, [allowed range]: meaning. `sleipnir config` lists them all.

perception:
  sparse_stereo:
    features:
      diameter_px: 9            # px, [5, 101]: receptive field diameter D (paper: 21)
      spacing_px: 3             # px, [1, 101]: distance between field centres along a grid row (paper: 13)
      grid: hexagonal           # hexagonal | rectangular: tiling of the fields
      min_contrast: 6.0         # grey levels, [0, 255]: edges weaker than this are no feature (paper preset: 12)
      two_d_ratio: 0.5          # [0, 1]: C (both orientations) when the weaker contrast is this share of the stronger
      max_offset_share: 0.6     # [0.1, 2]: an edge counts in a field within this share of the spacing (avoids double lines)
      decimation: 1             # [1, 4]: fields of D / n on the image reduced n times (paper preset: 2)
    matching:
      window_cols: 5            # fields, [1, 15]: window length along the epipolar line (the paper's 5 lie across its vertical one)
      window_rows: 3            # fields, [1, 15]: window height across the epipolar line (the paper's 3 lie along it)
      contrast_weight: 3.0      # [0, 50]: W of eq. (1) (paper: 3)
      max_disparity_px: 64.0    # px, [1, 1024]: largest disparity (the command's --max-disparity overrides it)
    refinement:
      enabled: true             # refine each isolated match along the epipolar line (past the paper)
      radius_px: 3              # px, [0, 64]: search +- this about the isolated disparity; 0 = the grid spacing
      half_width_px: 4          # px, [1, 15]: correlation window half width
      half_height_px: 3         # px, [0, 15]: correlation window half height
      min_correlation: 0.9      # [-1, 1]: weaker correlation peaks are dropped
      left_right_tolerance_px: 1.0  # px, [0, 8]: the search back from the other view must land this close
      edge_subpixel: false      # re-measure L/C edges with fields centred on them (exact on ideal edges, worse on natural images)
      subpixel: gradient        # parabola | gradient: subpixel step (gradient = Gauss-Newton, no pull to whole pixels)
      side_windows: true        # also match windows either side of the edge (depth steps)
      side_windows_reject: true # drop a match whose side windows disagree
      side_shift_px: 2          # px, [0, 10]: where only one side matches, the point moves this far onto it
      uniqueness_margin: 0.05   # [0, 1]: drop a match when another correlation peak over the whole range comes this close (0: off)
    polylines:
      max_disparity_jump_px: 2.0  # px, [0, 100]: neighbouring fields whose disparities differ more do not join
      min_vertices: 2           # [1, 1000]: shorter chains are dropped
      simplify_tolerance_m: 0.02  # m, [0, 10]: drop vertex B when |AB| + |BC| - |AC| is below this
      merge_matched: true       # II.D: polylines one polyline matches are combined where they continue each other
      readjust_tolerance_px: 0.0  # px, [0, 20]: II.D: re-match onto the main partner within this (0: off; worse polyline bad>1 on the shared pairs)
      reassemble: false         # II.D: rejoin split pieces whose partners agree (off: worse polyline bad>1 on the shared pairs)
      join_gap_fields: 1        # fields, [0, 5]: merging and reassembly bridge this many missing fields
      join_unmatched_reach_fields: 0.0  # fields, [0, 10]: II.D: a line with no disparity takes its neighbours' this close (0: off; worse on the shared pairs)
      smooth_radius_vertices: 1 # vertices, [0, 20]: II.E: median of the disparity over 2 r + 1 vertices along a line (0: off)
    build_polylines: true       # grow, match and fill polylines (II.C-II.E)
    keep_rough: false           # keep matches whose disparity is only the window's shift
    coarse_to_fine: false       # the paper's coarse grid as a prefilter for the fine one (slightly lower bad>1 on Middlebury, fewer points on KITTI)
    coarse_diameter_px: 21      # px, [5, 101]: the prefilter's field diameter (decimated 2x)
    coarse_spacing_px: 16       # px, [1, 101]: the prefilter's grid spacing
    coarse_margin_px: 6.0       # px, [0, 256]: fine search reaches this far beyond the coarse neighbours' disparities
    threads: 1                  # [1, 64]: bands of the grid matched in parallel (the command's --threads overrides it)
    raster: points              # points | polylines: what the rasterised disparity image holds
    raster_radius_px: 0         # px, [0, 20]: each point fills a (2 r + 1)^2 square
