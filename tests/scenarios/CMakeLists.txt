skyrelay_add_test(test_scenarios
  SOURCES loader_test.cpp validation_test.cpp round_trip_test.cpp default_test.cpp model_test.cpp
          radio_keys_test.cpp battery_pack_test.cpp
  LIBS skyrelay::scenarios skyrelay::common yaml-cpp)
