# Record and replay: the log a run writes (sim --record, drive --record) and replay's engine.
# Above control (it runs the Autopilot on a log); below the simulator and the vehicle program.
sleipnir_add_library(record DEPENDS sleipnir::core sleipnir::build_info sleipnir::drivers sleipnir::perception sleipnir::navigation sleipnir::control)
