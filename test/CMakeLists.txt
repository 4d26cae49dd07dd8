# unit/<lib>: GoogleTest, no network (memq:// at most).
# integration/: multi-process runs through `floe launch` in a network namespace.
# bench/<lib>: Google Benchmark programs, built but not run by ctest.
# fuzz/: the fuzz corpus of malformed inputs through the floe tool (label fuzz).
# -DFLOE_TEST_ONLY="core;runtime" limits the test folders configured (development aid).
foreach(tier unit integration bench)
  file(GLOB dirs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${tier} ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*)
  foreach(dir ${dirs})
    if(DEFINED FLOE_TEST_ONLY AND NOT dir IN_LIST FLOE_TEST_ONLY)
      continue()
    endif()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/${dir}/CMakeLists.txt)
      add_subdirectory(${tier}/${dir})
    endif()
  endforeach()
endforeach()
if(NOT DEFINED FLOE_TEST_ONLY OR "fuzz" IN_LIST FLOE_TEST_ONLY)
  add_subdirectory(fuzz)
endif()
