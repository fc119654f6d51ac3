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
  if(SLEIPNIR_SANITIZE MATCHES "thread")
    target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support/tsan_parallel_backend.cpp)
  endif()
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
  gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES
                       PROPERTIES LABELS ${folder})
endforeach()

# The vehicle's program holds no simulator code: nm finds no sleipnir::sim:: or sleipnir::eval::
# symbol in sleipnir-vehicle (and finds them in sleipnir, so the check can tell).
add_test(NAME Architecture.VehicleProgramHoldsNoSimulatorCode
         COMMAND ${CMAKE_COMMAND} -DVEHICLE=$<TARGET_FILE:sleipnir-vehicle> -DFULL=$<TARGET_FILE:sleipnir>
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckNoSimulatorSymbols.cmake)
set_tests_properties(Architecture.VehicleProgramHoldsNoSimulatorCode PROPERTIES LABELS apps)

# A campaign on a real one-node Slurm (munged, slurmctld, slurmd started and stopped by the
# script); skips with the reason when it cannot start them (not root, no slurm-wlm or munge).
add_test(NAME Eval.SlurmCampaignMergesLikeJobs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval/slurm_campaign_test.sh $<TARGET_FILE:sleipnir> ${PROJECT_SOURCE_DIR})
set_tests_properties(Eval.SlurmCampaignMergesLikeJobs PROPERTIES LABELS eval SKIP_RETURN_CODE 77 TIMEOUT 600)

# Test names are short and readable (no parameter dumped as bytes).
add_test(NAME Tests.NamesAreShortAndReadable
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -P ${PROJECT_SOURCE_DIR}/cmake/CheckTestNames.cmake)
set_tests_properties(Tests.NamesAreShortAndReadable PROPERTIES LABELS readme)

# The README's commands run as it says (scripts/check-readme.py), and the runner catches a broken
# README (a wrong flag, an exit status, an unclosed fence, a hang, a write into the tree).
add_test(NAME Readme.CheckerCatchesBrokenReadmes
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/readme/check_readme_test.py ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE:sleipnir>)
add_test(NAME Readme.CommandsRunAsTheReadmeSays
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check-readme.py --readme ${PROJECT_SOURCE_DIR}/README.md
                 --project ${PROJECT_SOURCE_DIR} --program $<TARGET_FILE:sleipnir>)
set_tests_properties(Readme.CheckerCatchesBrokenReadmes Readme.CommandsRunAsTheReadmeSays PROPERTIES LABELS readme
                     TIMEOUT 900)
