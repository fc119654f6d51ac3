sleipnir_add_library(core DEPENDS yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Eigen3::Eigen Threads::Threads)
# The source tree's path is compiled into one file only (paths.cpp), so that two checkouts share
# every other object in a compiler cache.
set_source_files_properties(src/paths.cpp PROPERTIES COMPILE_DEFINITIONS SLEIPNIR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The build's identity (version, source revision: core/build_info.hpp) is its own small library,
# linked by what records it (record/, and through it eval/ and the programs), because the revision
# is regenerated on every build into one header that only core/revision/build_info.cpp includes:
# unchanged, it rebuilds nothing; changed, it relinks only those.
set(revision_header ${CMAKE_CURRENT_BINARY_DIR}/generated/sleipnir_source_revision.h)
add_custom_target(sleipnir_source_revision
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${revision_header}
                          -P ${PROJECT_SOURCE_DIR}/cmake/SourceRevision.cmake
                  BYPRODUCTS ${revision_header}
                  COMMENT "Source revision" VERBATIM)
add_library(sleipnir_build_info STATIC revision/build_info.cpp)
add_library(sleipnir::build_info ALIAS sleipnir_build_info)
add_dependencies(sleipnir_build_info sleipnir_source_revision)
target_include_directories(sleipnir_build_info PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                               PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(sleipnir_build_info PRIVATE SLEIPNIR_VERSION="${PROJECT_VERSION}")
target_link_libraries(sleipnir_build_info PRIVATE sleipnir_warnings)
