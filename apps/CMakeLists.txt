# The sleipnir program: thin; each subcommand lives in its own cmd_*.cpp and registers itself in main.cpp.
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sleipnir ${app_sources})
target_link_libraries(sleipnir PRIVATE sleipnir::sim CLI11::CLI11 spdlog::spdlog sleipnir_warnings)
set_target_properties(sleipnir PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
