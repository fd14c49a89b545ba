skyrelay_add_test(test_cosim
  SOURCES h5_test.cpp run_test.cpp
  LIBS skyrelay::cosim)
