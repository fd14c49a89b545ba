#pragma once
// Small value helpers shared by the CPU geometry and the GL renderer (private to render/).

#include <Eigen/Core>
#include <array>

#include "skyrelay/render/scene.hpp"

namespace skyrelay::render::detail {

inline Eigen::Vector3d v3(const Vec3& v) {
  return {v.x, v.y, v.z};
}

/// Linear RGBA in [0, 1].
struct Rgba {
  float r, g, b, a;
};
inline Rgba rgba(const std::array<float, 3>& c, float a = 1.0f) {
  return {c[0], c[1], c[2], a};
}

}  // namespace skyrelay::render::detail
