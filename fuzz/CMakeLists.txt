# libFuzzer targets: one executable per fuzz/*_fuzz.cpp, built with clang when
# -DSLEIPNIR_BUILD_FUZZ=ON (use a separate build folder: the libraries are instrumented too).
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DSLEIPNIR_BUILD_FUZZ=ON
#   cmake --build build-fuzz --target dbc_fuzz && build-fuzz/fuzz/dbc_fuzz -max_total_time=60
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SLEIPNIR_BUILD_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()

set(sleipnir_fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
# The parsers live in these libraries: instrument them so coverage guides the fuzzer.
foreach(lib sleipnir_core sleipnir_drivers)
  if(TARGET ${lib})
    get_target_property(kind ${lib} TYPE)
    if(NOT kind STREQUAL "INTERFACE_LIBRARY")
      target_compile_options(${lib} PRIVATE ${sleipnir_fuzz_flags})
    endif()
  endif()
endforeach()

file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${fuzz_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE sleipnir::sim sleipnir_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()
