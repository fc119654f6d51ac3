# sleipnir_add_library(NAME DEPENDS ...): one library per code folder.
# Sources are every src/*.cpp of the folder; public headers live in include/sleipnir/<folder>/.
function(sleipnir_add_library name)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  if(NOT sources)  # a folder with headers only so far
    add_library(sleipnir_${name} INTERFACE)
    target_include_directories(sleipnir_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(sleipnir_${name} INTERFACE ${ARG_DEPENDS})
    add_library(sleipnir::${name} ALIAS sleipnir_${name})
    return()
  endif()
  add_library(sleipnir_${name} STATIC ${sources})
  add_library(sleipnir::${name} ALIAS sleipnir_${name})
  target_include_directories(sleipnir_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(sleipnir_${name} PUBLIC ${ARG_DEPENDS} PRIVATE sleipnir_warnings)
endfunction()
