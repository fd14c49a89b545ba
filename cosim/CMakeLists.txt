# The run loop that joins planner, flight and radio, and the HDF5 log.
add_library(skyrelay_cosim
  src/h5.cpp
  src/flight.cpp
  src/bullet_flight.cpp
  src/run.cpp
  src/session.cpp
  src/validation.cpp
  src/log.cpp
  src/log_layout.cpp
  src/replay.cpp
  src/sweep.cpp
  src/sweep_spec.cpp
  src/sweep_h5.cpp
  src/sweep_dir.cpp
  src/sweep_slurm.cpp
  src/sweep_journal.cpp
  src/sweep_stats.cpp)
add_library(skyrelay::cosim ALIAS skyrelay_cosim)
target_include_directories(skyrelay_cosim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(skyrelay_cosim PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(skyrelay_cosim PRIVATE ${HDF5_DEFINITIONS}
  SKYRELAY_VERSION="${PROJECT_VERSION}")
target_link_libraries(skyrelay_cosim
  # physics is public: run.hpp, flight.hpp and validation.hpp expose its simulator types.
  PUBLIC skyrelay::scenarios skyrelay::planner skyrelay::radio skyrelay::render_scene
  skyrelay::physics
  PRIVATE ${HDF5_C_HL_LIBRARIES} ${HDF5_C_LIBRARIES} Threads::Threads yaml-cpp
  nlohmann_json::nlohmann_json
  skyrelay::common
  skyrelay::warnings)
