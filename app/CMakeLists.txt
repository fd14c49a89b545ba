# The skyrelay command line: thin; everything it does lives in the libraries.
# One file per group of subcommands, registered in main.cpp.
add_executable(skyrelay main.cpp cmd_core.cpp cmd_sweep.cpp cmd_validate.cpp cmd_render.cpp cmd_propeller.cpp cmd_vehicle.cpp render_job.cpp)
target_link_libraries(skyrelay PRIVATE skyrelay::cosim skyrelay::scenarios CLI11::CLI11 nlohmann_json::nlohmann_json skyrelay::warnings)
if(TARGET skyrelay::render_gl)
  target_link_libraries(skyrelay PRIVATE skyrelay::render_gl)
  target_compile_definitions(skyrelay PRIVATE SKYRELAY_HAVE_RENDER=1)
endif()
