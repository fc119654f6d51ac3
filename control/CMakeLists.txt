sleipnir_add_library(control DEPENDS sleipnir::core sleipnir::navigation sleipnir::drivers)
