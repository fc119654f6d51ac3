# The vehicle: its configuration (the root parameter table of every section the stack reads) and
# the real-time drive loop that `sleipnir drive` runs (camera hand-over, stop and finish rules).
# It links no simulator code: cmake/CheckLayering.cmake and the Architecture test keep it so.
sleipnir_add_library(vehicle DEPENDS sleipnir::core sleipnir::drivers sleipnir::perception sleipnir::navigation
                                     sleipnir::control sleipnir::record sleipnir::report sleipnir::telemetry Threads::Threads)
