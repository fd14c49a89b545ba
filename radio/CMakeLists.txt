# Link models of the paper (Sec. II-B): Eigen only, no knowledge of flight.
add_library(skyrelay_radio src/link.cpp src/oriented.cpp)
add_library(skyrelay::radio ALIAS skyrelay_radio)
target_include_directories(skyrelay_radio PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skyrelay_radio PUBLIC skyrelay::common Eigen3::Eigen PRIVATE skyrelay::warnings)
