# Offscreen rendering. Two targets:
#   skyrelay::render_scene  the Scene struct (pure data), its colour scales, the frame's
#                           geometry built on the CPU and label placement; always built, so
#                           cosim can describe frames and tests can check geometry and
#                           labels without any GL around.
#   skyrelay::render_gl     the OSMesa renderer, PNG and ffmpeg video; only when OSMesa,
#                           FreeType and libpng are found. Consumers test if(TARGET ...).
add_library(skyrelay_render_scene src/scene.cpp src/geometry.cpp src/labels.cpp)
add_library(skyrelay::render_scene ALIAS skyrelay_render_scene)
target_include_directories(skyrelay_render_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(skyrelay_render_scene PUBLIC skyrelay::common PRIVATE Eigen3::Eigen skyrelay::warnings)

pkg_check_modules(FREETYPE IMPORTED_TARGET freetype2)
if(OSMESA_FOUND AND FREETYPE_FOUND AND PNG_FOUND)
  add_library(skyrelay_render_gl
    src/renderer.cpp
    src/text.cpp
    src/png.cpp
    src/video.cpp)
  add_library(skyrelay::render_gl ALIAS skyrelay_render_gl)
  target_link_libraries(skyrelay_render_gl
    PUBLIC skyrelay::render_scene
    PRIVATE PkgConfig::OSMESA PkgConfig::FREETYPE PkgConfig::PNG Eigen3::Eigen skyrelay::warnings)
  message(STATUS "skyrelay: rendering enabled (OSMesa ${OSMESA_VERSION}, FreeType, libpng)")
else()
  message(STATUS "skyrelay: rendering disabled (needs pkg-config osmesa, freetype2, libpng)")
endif()
