sleipnir_add_library(perception DEPENDS sleipnir::core ${OpenCV_LIBS})
# The dense matcher's kernels and the sparse refinement's correlation curve take square roots of
# whole vectors; without errno (never set: the arguments are never negative) GCC emits one vsqrtps
# per 8 lanes instead of a call per lane.
set_source_files_properties(src/dense_stereo.cpp src/sparse_refinement.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno")
