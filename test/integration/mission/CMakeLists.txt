# The under-ice mission through `floe launch` (issues 4 and 6).
floe_add_netns_test(mission.adaptive_300s COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mission.sh adaptive TIMEOUT 900)
floe_add_netns_test(mission.ridge_seeds_300s COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mission.sh ridge_seeds TIMEOUT 900)
floe_add_netns_test(mission.box_face COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mission.sh box_face TIMEOUT 600)
floe_add_netns_test(mission.lawnmower_300s COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mission.sh lawnmower TIMEOUT 600)
floe_add_netns_test(mission.gp_replica COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gp_replica.sh TIMEOUT 600)
floe_add_netns_test(mission.gp_fit_online COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gp_fit_online.sh TIMEOUT 600)
# The fault table (README "Faults"): injected through the faults: block.
# realtime_loss (30 % loss in realtime, faults.sh) is not a test here yet: on
# config/paper.yaml it still touched ridge 1 in one run of three (README, "Faults").
foreach(c stp_stopped ltp_stopped control_stopped gp_stopped control_killed gp_killed loss_named lockstep_loss
          dvl_nan dvl_frozen chla_nan chla_frozen)
  floe_add_netns_test(mission.fault_${c} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults.sh ${c} TIMEOUT 600)
endforeach()
