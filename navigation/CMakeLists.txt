sleipnir_add_library(navigation DEPENDS sleipnir::core sleipnir::drivers sleipnir::perception sleipnir_geographiclib sleipnir_ompl fmt::fmt tinyxml2::tinyxml2)
