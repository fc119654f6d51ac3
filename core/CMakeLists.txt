sleipnir_add_library(core DEPENDS yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Eigen3::Eigen Threads::Threads)
# The source tree's path is compiled into one file only (paths.cpp), so that two checkouts share
# every other object in a compiler cache.
set_source_files_properties(src/paths.cpp PROPERTIES COMPILE_DEFINITIONS SLEIPNIR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
