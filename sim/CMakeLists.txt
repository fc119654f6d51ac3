sleipnir_add_library(sim DEPENDS Threads::Threads sleipnir::core sleipnir::drivers sleipnir::perception sleipnir::navigation sleipnir::control)
