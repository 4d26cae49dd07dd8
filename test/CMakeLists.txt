# unit/<lib>: GoogleTest, no network (memq:// at most).
# integration/: multi-process runs through `floe launch` in a network namespace.
# bench/<lib>: Google Benchmark programs, built but not run by ctest.
foreach(tier unit integration bench)
  file(GLOB dirs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/${tier} ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/*)
  foreach(dir ${dirs})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${tier}/${dir}/CMakeLists.txt)
      add_subdirectory(${tier}/${dir})
    endif()
  endforeach()
endforeach()
