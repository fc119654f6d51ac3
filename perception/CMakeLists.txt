sleipnir_add_library(perception DEPENDS sleipnir::core ${OpenCV_LIBS})
