# Multi-process runtime tests through `floe launch`, each in its own network namespace.
foreach(t lockstep_determinism realtime_warp sigterm_stops_all abort_names_child restart_brings_back spy_headless
          barrier_timeout_names_participant hung_process_restarted)
  floe_add_netns_test(runtime.${t} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${t}.sh TIMEOUT 180)
endforeach()
