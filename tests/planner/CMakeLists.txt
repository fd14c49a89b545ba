skyrelay_add_test(test_planner
  SOURCES power_test.cpp schedule_test.cpp plan_test.cpp
          milp_test.cpp trajectory_test.cpp tour_test.cpp sca_test.cpp alg1_test.cpp
          steady_tilt_test.cpp replan_test.cpp
  LIBS skyrelay::planner)
# sca_test checks the private SCA subproblem's gradients against finite differences.
target_include_directories(test_planner PRIVATE ${PROJECT_SOURCE_DIR}/planner/src)
