#include "skyrelay/render/scene.hpp"

#include <algorithm>
#include <cmath>

namespace skyrelay::render {

std::array<float, 3> snr_colour(double snr_db, double min_db, double max_db) {
  // Red -> amber -> green: "bad -> good" reads without a legend; the legend shows numbers.
  static constexpr std::array<std::array<float, 3>, 5> stops{{{0.80f, 0.10f, 0.12f},
                                                              {0.95f, 0.42f, 0.10f},
                                                              {0.98f, 0.80f, 0.15f},
                                                              {0.55f, 0.85f, 0.20f},
                                                              {0.10f, 0.72f, 0.30f}}};
  double u = max_db > min_db ? (snr_db - min_db) / (max_db - min_db) : 0.5;
  if (!std::isfinite(u)) u = 0.0;
  u = std::clamp(u, 0.0, 1.0) * static_cast<double>(stops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(u), stops.size() - 2);
  const auto f = static_cast<float>(u - static_cast<double>(i));
  std::array<float, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = stops[i][k] * (1.0f - f) + stops[i + 1][k] * f;
  return c;
}

std::array<float, 3> gn_state_colour(GnState state) {
  switch (state) {
    case GnState::served:
      return {0.05f, 0.70f, 0.95f};  // cyan: "this one is talking now"
    case GnState::outage:
      return {0.90f, 0.15f, 0.15f};
    case GnState::waiting:
      break;
  }
  return {0.92f, 0.93f, 0.96f};
}

}  // namespace skyrelay::render
