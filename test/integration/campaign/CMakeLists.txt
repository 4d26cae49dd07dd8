# floe campaign (issue 15). Not inside one network namespace: the campaign
# gives each mission its own (scripts/netns-run), which is what is tested.
foreach(case parallel slurm)
  add_test(NAME campaign.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_${case}.sh)
  set_tests_properties(campaign.${case} PROPERTIES LABELS "integration" TIMEOUT 400
    ENVIRONMENT "FLOE_BIN_DIR=${CMAKE_BINARY_DIR}/bin;FLOE_SOURCE_DIR=${FLOE_SOURCE_DIR};FLOE_SHARED_DIR=${FLOE_SHARED_DIR}")
endforeach()
set_tests_properties(campaign.slurm PROPERTIES SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
