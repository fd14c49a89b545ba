skyrelay_add_test(test_physics
  SOURCES aero_test.cpp battery_test.cpp bemt_flight_test.cpp bldc_test.cpp flight_test.cpp motor_test.cpp
    reference_test.cpp rotor_test.cpp trim_test.cpp
  LIBS skyrelay::physics)
