#pragma once
// Row-major flattening of small fixed-size vectors for (T, 3) / (T, 4) HDF5 datasets.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace skyrelay::cosim::detail {

template <int Rows>
std::vector<double> flatten(const std::vector<Eigen::Matrix<double, Rows, 1>>& v) {
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(Rows) * v.size());
  for (const auto& x : v) out.insert(out.end(), x.data(), x.data() + Rows);
  return out;
}

inline std::vector<double> flatten(const std::vector<std::array<double, 4>>& v) {
  std::vector<double> out;
  out.reserve(4 * v.size());
  for (const auto& x : v) out.insert(out.end(), x.begin(), x.end());
  return out;
}

}  // namespace skyrelay::cosim::detail
