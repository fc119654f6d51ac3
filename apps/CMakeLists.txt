# The sleipnir program: thin; each subcommand lives in its own cmd_*.cpp and registers itself in
# main.cpp. The vehicle's commands link nothing of the simulator: they are one library, and
# `sleipnir-vehicle` is built from it alone (cmake/CheckLayering.cmake and the Architecture test
# keep it so). `sleipnir` adds the simulator's commands.
set(vehicle_commands cmd_route.cpp cmd_gps.cpp cmd_can.cpp cmd_stereo.cpp cmd_stereo_calibrate.cpp cmd_stereo_ground.cpp cmd_vfh.cpp
                     cmd_replay.cpp cmd_drive.cpp cmd_config.cpp cmd_log.cpp log_setup.cpp run_program.cpp)
set(sim_commands cmd_sim.cpp cmd_sim_merge.cpp cmd_sim_table2.cpp cmd_sim_bench.cpp cmd_render.cpp cmd_can_drill.cpp)

add_library(sleipnir_vehicle_commands STATIC ${vehicle_commands})
target_link_libraries(sleipnir_vehicle_commands PUBLIC sleipnir::vehicle CLI11::CLI11 PRIVATE sleipnir_warnings)
add_library(sleipnir_sim_commands STATIC ${sim_commands})
target_link_libraries(sleipnir_sim_commands PUBLIC sleipnir_vehicle_commands sleipnir::eval PRIVATE sleipnir_warnings)

add_executable(sleipnir main.cpp)
target_link_libraries(sleipnir PRIVATE sleipnir_sim_commands sleipnir_warnings)
add_executable(sleipnir-vehicle main.cpp)
target_compile_definitions(sleipnir-vehicle PRIVATE SLEIPNIR_VEHICLE_ONLY)
target_link_libraries(sleipnir-vehicle PRIVATE sleipnir_vehicle_commands sleipnir_warnings)
set_target_properties(sleipnir sleipnir-vehicle PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

sleipnir_check_no_dependency(sleipnir-vehicle sleipnir_sim sleipnir_eval)
