skyrelay_add_test(test_physics
  SOURCES aero_test.cpp flight_test.cpp motor_test.cpp reference_test.cpp
  LIBS skyrelay::physics)
