# Every dependency comes from Debian 12's archive (scripts/install-deps.sh installs them).
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(ompl REQUIRED)
find_package(Boost 1.74 REQUIRED)  # headers: Beast and Asio for the live view
find_package(tinyxml2 REQUIRED)    # GPX and KML routes
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial)

# GeographicLib ships a Find module (no config package) in Debian.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
add_library(sleipnir_geographiclib INTERFACE)
target_include_directories(sleipnir_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(sleipnir_geographiclib INTERFACE ${GeographicLib_LIBRARIES})

# OMPL exports variables, not targets.
add_library(sleipnir_ompl INTERFACE)
target_include_directories(sleipnir_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
target_link_libraries(sleipnir_ompl INTERFACE ${OMPL_LIBRARIES})

if(SLEIPNIR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(SLEIPNIR_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
