# Power model, schedules and trajectories (Sec. II-C and III). Uses radio.
# CBC (MILP schedule, PA.2) and NLopt (SCA trajectory steps, PQ.4) are private:
# none of their types appear in the public headers.
add_library(skyrelay_planner
  src/power.cpp
  src/schedule.cpp
  src/plan.cpp
  src/milp.cpp
  src/trajectory.cpp
  src/sca.cpp
  src/alg1.cpp
  src/replan.cpp)
add_library(skyrelay::planner ALIAS skyrelay_planner)
target_include_directories(skyrelay_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skyrelay_planner
  PUBLIC skyrelay::radio skyrelay::common Eigen3::Eigen
  PRIVATE skyrelay::warnings PkgConfig::CBC PkgConfig::NLOPT Threads::Threads)
