# One GoogleTest executable per code folder: tests/<folder>/*_test.cpp -> <folder>_tests.
add_library(sleipnir_test_support INTERFACE)
target_include_directories(sleipnir_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

foreach(folder core drivers perception navigation control record report telemetry vehicle sim eval apps)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT test_sources)
    continue()
  endif()
  set(target ${folder}_tests)
  add_executable(${target} ${test_sources})
  if(folder STREQUAL "apps")
    target_link_libraries(${target} PRIVATE sleipnir::eval)
    add_dependencies(${target} sleipnir)
    target_compile_definitions(${target} PRIVATE SLEIPNIR_BINARY="$<TARGET_FILE:sleipnir>")
  elseif(folder MATCHES "^(record|telemetry|vehicle)$")
    # The log's and the drive loop's tests drive them against the simulator's world.
    target_link_libraries(${target} PRIVATE sleipnir::${folder} sleipnir::eval)
  else()
    target_link_libraries(${target} PRIVATE sleipnir::${folder})
  endif()
  target_link_libraries(${target} PRIVATE sleipnir_test_support GTest::gtest GTest::gmock GTest::gtest_main sleipnir_warnings)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS ${folder})
endforeach()

# The vehicle's program holds no simulator code: nm finds no sleipnir::sim:: or sleipnir::eval::
# symbol in sleipnir-vehicle (and finds them in sleipnir, so the check can tell).
add_test(NAME Architecture.VehicleProgramHoldsNoSimulatorCode
         COMMAND ${CMAKE_COMMAND} -DVEHICLE=$<TARGET_FILE:sleipnir-vehicle> -DFULL=$<TARGET_FILE:sleipnir>
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoSimulatorSymbols.cmake)
set_tests_properties(Architecture.VehicleProgramHoldsNoSimulatorCode PROPERTIES LABELS apps)
