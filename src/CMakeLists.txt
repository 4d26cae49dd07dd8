# One library per concern. The algorithm libraries (world, vehicle, control,
# gp, planning) know nothing of LCM or clocks; only runtime does.
foreach(lib core ipopt_support world vehicle control gp planning runtime report)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
