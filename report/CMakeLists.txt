# Every picture and report a command writes: tracks over the corridor, depth, polar histograms,
# fault timelines, actuator traces, the paper's figures, report.html. It draws plain data that
# the vehicle and the simulator both produce, so it knows nothing of the simulator.
sleipnir_add_library(report DEPENDS sleipnir::core sleipnir::drivers sleipnir::perception sleipnir::navigation sleipnir::control)
