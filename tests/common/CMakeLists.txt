skyrelay_add_test(test_common SOURCES rng_test.cpp units_test.cpp LIBS skyrelay::common)
