# floe-sim + floe-control in lockstep on scripted references (issue 3 numbers).
foreach(c line turn depth dive ridge)
  floe_add_netns_test(vehicle.closed_loop.${c} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/closed_loop.sh ${c} TIMEOUT 300)
endforeach()
