# libFuzzer targets: every fuzz/<name>_fuzz.cpp becomes the program <name>_fuzz (adding a target
# is adding one file). Each defines LLVMFuzzerTestOneInput and links the whole stack.
# Needs clang: scripts/fuzz.sh configures build-fuzz/ with CC=clang CXX=clang++
# -DSLEIPNIR_BUILD_FUZZ=ON (the top-level CMakeLists then instruments every library with
# -fsanitize=fuzzer-no-link,address,undefined) and runs each target for a fixed time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "SLEIPNIR_BUILD_FUZZ needs clang for libFuzzer; no fuzz targets with ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${fuzz_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sleipnir::eval)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
