sleipnir_add_library(sim DEPENDS sleipnir::core sleipnir::drivers sleipnir::perception sleipnir::navigation sleipnir::control)
