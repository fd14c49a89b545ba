# The skyrelay command line: thin, everything it does lives in the libraries.
add_executable(skyrelay main.cpp)
target_link_libraries(skyrelay PRIVATE skyrelay::cosim skyrelay::scenarios CLI11::CLI11 skyrelay::warnings)
