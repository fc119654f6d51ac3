# Telemetry: the stack's topics for the tools robotics teams look with (Foxglove): MCAP files
# written from the specification, and the live view over the Foxglove WebSocket protocol
# (Boost.Beast). Above record (it exports logs); the vehicle's commands link it, so it links
# nothing of the simulator.
sleipnir_add_library(telemetry DEPENDS sleipnir::core sleipnir::drivers sleipnir::perception sleipnir::navigation
                     sleipnir::control sleipnir::record Boost::headers Threads::Threads)
