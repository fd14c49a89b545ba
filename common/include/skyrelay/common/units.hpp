#pragma once
// Conversions used only at the edges (scenario files, printed summaries, logs):
// everything inside skyrelay is SI and linear.

#include <cmath>

namespace skyrelay {

/// Power ratio in dB -> linear ratio.
inline double db_to_linear(double value_db) {
  return std::pow(10.0, value_db / 10.0);
}
/// Linear power ratio -> dB. Returns -inf for 0.
inline double linear_to_db(double ratio) {
  return 10.0 * std::log10(ratio);
}
/// dBm -> watts.
inline double dbm_to_w(double value_dbm) {
  return 1e-3 * db_to_linear(value_dbm);
}
/// watts -> dBm.
inline double w_to_dbm(double value_w) {
  return linear_to_db(value_w / 1e-3);
}
/// km/h -> m/s.
inline double kmh_to_mps(double value_kmh) {
  return value_kmh / 3.6;
}
/// Wh -> J.
inline double wh_to_j(double value_wh) {
  return value_wh * 3600.0;
}

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace skyrelay
