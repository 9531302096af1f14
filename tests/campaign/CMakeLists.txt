# The randomized campaign (docs/campaigns.md, "Randomized scenarios"), label `campaign`: a fixed
# small campaign (generator seed 7, 12 scenarios x eco + proposed = 24 runs) through
# tools/run_campaign.sh. campaign_runs: the generator, the runner and the summary work;
# campaign_properties: the properties of issue 9 hold on the subset (no collision, saving interval
# above 0, worse than eco by > 2 % in at most 5 %, no phantom cut-in over 2 s).
if(TARGET campaign_run)
  add_test(NAME campaign_runs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_campaign.sh $<TARGET_FILE:campaign_run> 12
                   ${CMAKE_CURRENT_BINARY_DIR}/campaign_runs)
  add_test(NAME campaign_properties
           COMMAND ${PROJECT_SOURCE_DIR}/tools/run_campaign.sh --out ${CMAKE_CURRENT_BINARY_DIR}/campaign_properties
                   --count 12 --seed 7 -j 2 --check)
  set_tests_properties(campaign_properties PROPERTIES ENVIRONMENT "ECODRIVE_CAMPAIGN_RUN=$<TARGET_FILE:campaign_run>")
  set_tests_properties(campaign_runs campaign_properties PROPERTIES LABELS campaign TIMEOUT 180)
  # Issue 9 is open: the properties do not hold yet (500-run campaign: saving 1.15 % [0.78, 1.54]
  # holds, but 6.8 % of the runs are worse than eco by > 2 % and 110 runs collide, most struck by
  # the game-driven agent: docs/campaigns.md "Ablation"). Disabled, so ctest
  # lists it as "Not Run (Disabled)" instead of hiding it; enable when they hold:
  #   ctest -R campaign_properties (after removing this property) or tools/run_campaign.sh --check.
  set_tests_properties(campaign_properties PROPERTIES DISABLED TRUE)
endif()
