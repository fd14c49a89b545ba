skyrelay_add_test(test_common SOURCES isolate_test.cpp json_text_test.cpp rng_test.cpp units_test.cpp
  LIBS skyrelay::common nlohmann_json::nlohmann_json)
