skyrelay_add_test(test_cosim
  SOURCES h5_test.cpp run_test.cpp sweep_test.cpp sweep_folder_test.cpp validation_test.cpp worker_pool_test.cpp
    oriented_run_test.cpp log_layout_test.cpp session_test.cpp replan_run_test.cpp
    guarantee_test.cpp alg1_layouts_test.cpp
  LIBS skyrelay::cosim)
target_include_directories(test_cosim PRIVATE ${PROJECT_SOURCE_DIR}/cosim/src)
