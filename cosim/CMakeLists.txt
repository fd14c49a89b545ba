# The run loop that joins planner, flight and radio, and the HDF5 log.
add_library(skyrelay_cosim
  src/h5.cpp
  src/flight.cpp
  src/run.cpp
  src/log.cpp)
add_library(skyrelay::cosim ALIAS skyrelay_cosim)
target_include_directories(skyrelay_cosim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(skyrelay_cosim PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(skyrelay_cosim PRIVATE ${HDF5_DEFINITIONS}
  SKYRELAY_VERSION="${PROJECT_VERSION}")
target_link_libraries(skyrelay_cosim
  PUBLIC skyrelay::scenarios skyrelay::planner skyrelay::radio
  PRIVATE ${HDF5_C_LIBRARIES} skyrelay::warnings)
