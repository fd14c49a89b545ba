skyrelay_add_test(test_cosim
  SOURCES h5_test.cpp run_test.cpp sweep_test.cpp validation_test.cpp oriented_run_test.cpp
  LIBS skyrelay::cosim)
