cmake_minimum_required(VERSION 3.25)
project(sleipnir VERSION 0.1.0 LANGUAGES C CXX)

# sleipnir: GPS waypoint driving with stereo vision for an off-road vehicle.
# One library target per code folder; dependencies point one way (docs/ARCHITECTURE.md):
#   core <- drivers, perception <- navigation <- control <- record, report <- vehicle; record <- telemetry
#   control <- sim;  sim, record, report, vehicle <- eval;  vehicle <- apps (vehicle commands), eval <- apps

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SLEIPNIR_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(SLEIPNIR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SLEIPNIR_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SLEIPNIR_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_library(sleipnir_warnings INTERFACE)
target_compile_options(sleipnir_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 reports -Wrestrict false positives inside std::string concatenation (GCC bug 105329).
  target_compile_options(sleipnir_warnings INTERFACE -Wno-restrict)
endif()
if(SLEIPNIR_WERROR)
  target_compile_options(sleipnir_warnings INTERFACE -Werror)
endif()

include(cmake/Dependencies.cmake)
include(cmake/SleipnirLibrary.cmake)
include(cmake/CheckLayering.cmake)


# Sanitizers over the whole build (scripts/sanitize.sh): "address,undefined" or "thread". Every
# finding stops the program (-fno-sanitize-recover), so a test that triggers one fails with the report.
set(SLEIPNIR_SANITIZE "" CACHE STRING "Sanitizers for every target: address,undefined or thread (empty: none)")
if(SLEIPNIR_SANITIZE)
  add_compile_options(-fsanitize=${SLEIPNIR_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${SLEIPNIR_SANITIZE})
  if(SLEIPNIR_SANITIZE MATCHES "thread")
    # Boost.Asio (the Foxglove server in telemetry/) orders its handlers with
    # std::atomic_thread_fence, which ThreadSanitizer does not model; GCC says so (-Wtsan). Kept
    # as a warning, not an error: a race TSan then reports inside Asio's fences is checked by hand.
    add_compile_options(-Wno-error=tsan)
  endif()
endif()

if(SLEIPNIR_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # Coverage and sanitizers in every library the fuzz targets (fuzz/*_fuzz.cpp) reach.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(perception)
add_subdirectory(navigation)
add_subdirectory(control)
add_subdirectory(record)
add_subdirectory(report)
add_subdirectory(telemetry)
add_subdirectory(vehicle)
add_subdirectory(sim)
add_subdirectory(eval)
add_subdirectory(apps)
sleipnir_check_no_dependency(sleipnir_vehicle sleipnir_sim sleipnir_eval)
sleipnir_check_no_dependency(sleipnir_record sleipnir_sim sleipnir_eval sleipnir_vehicle)
sleipnir_check_no_dependency(sleipnir_report sleipnir_sim sleipnir_eval sleipnir_vehicle sleipnir_record)
sleipnir_check_no_dependency(sleipnir_telemetry sleipnir_sim sleipnir_eval sleipnir_vehicle)

if(SLEIPNIR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SLEIPNIR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SLEIPNIR_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
