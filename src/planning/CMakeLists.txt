# floe_planning: the planners' model (RK4), the LTP/STP NLP (Ipopt TNLP with
# hand-coded derivatives), problem files and answers, multistart, the
# planners' fallback semantics and a random problem generator.
# The LTP's reward uses floe_gp.
add_library(floe_planning
  config.cpp
  fallback.cpp
  generator.cpp
  lawnmower.cpp
  ltp_objective.cpp
  ltp_session.cpp
  model.cpp
  multistart.cpp
  planners.cpp
  problem.cpp
  plan_sequence.cpp
  problem_file.cpp
  shooting_nlp.cpp
  solver.cpp
  stp_tracker.cpp)
target_include_directories(floe_planning PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_planning PUBLIC floe_core floe_gp floe_ipopt_support PkgConfig::IPOPT PRIVATE floe_warnings)
