sleipnir_add_library(core DEPENDS yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Eigen3::Eigen Threads::Threads)
