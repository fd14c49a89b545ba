skyrelay_add_test(test_radio SOURCES link_test.cpp oriented_test.cpp LIBS skyrelay::radio)
