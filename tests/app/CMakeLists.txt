skyrelay_add_test(test_app SOURCES cli_test.cpp LIBS skyrelay::cosim)
target_compile_definitions(test_app PRIVATE SKYRELAY_BIN="$<TARGET_FILE:skyrelay>")
add_dependencies(test_app skyrelay)
