sleipnir_add_library(drivers DEPENDS sleipnir::core PkgConfig::LIBSERIAL sleipnir_geographiclib util ${OpenCV_LIBS})
