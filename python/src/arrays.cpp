#include "core.hpp"

namespace skyrelay::python {
namespace {

static_assert(sizeof(int) == sizeof(std::int32_t), "served_gn columns are int32 in the log");
static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "rows of 3 doubles, no padding");
static_assert(sizeof(Eigen::Vector4d) == 4 * sizeof(double), "rows of 4 doubles, no padding");
static_assert(sizeof(std::array<double, 4>) == 4 * sizeof(double), "rows of 4 doubles");

// The views alias the record: writing through one would change what fly() reads, so they are
// read-only (.copy() for a writable array).
py::array read_only(py::array a) {
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

template <class T>
py::array make_view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  if (data == nullptr) return read_only(py::array_t<T>(shape));  // empty: nothing to alias
  return read_only(py::array_t<T>(std::move(shape), data, owner));
}

template <class Row>
py::array rows_view(const std::vector<Row>& v, py::ssize_t cols, py::handle owner) {
  const double* data = v.empty() ? nullptr : reinterpret_cast<const double*>(v.data());
  return make_view(data, {static_cast<py::ssize_t>(v.size()), cols}, owner);
}

template <class T>
py::array span_array(std::span<const T> data, const std::vector<std::uint64_t>& dims,
                     bool in_record, py::handle owner) {
  std::vector<py::ssize_t> shape(dims.begin(), dims.end());
  if (in_record) return make_view(data.empty() ? nullptr : data.data(), std::move(shape), owner);
  py::array_t<T> out(std::move(shape));
  std::copy(data.begin(), data.end(), out.mutable_data());
  return out;
}

}  // namespace

py::array log_array(std::span<const double> data, const std::vector<std::uint64_t>& dims,
                    bool in_record, py::handle owner) {
  return span_array(data, dims, in_record, owner);
}

py::array log_array(std::span<const std::int32_t> data, const std::vector<std::uint64_t>& dims,
                    bool in_record, py::handle owner) {
  return span_array(data, dims, in_record, owner);
}

py::array view(const std::vector<double>& v, py::handle owner) {
  return make_view(v.empty() ? nullptr : v.data(), {static_cast<py::ssize_t>(v.size())}, owner);
}

py::array view(const std::vector<int>& v, py::handle owner) {
  return make_view(v.empty() ? nullptr : reinterpret_cast<const std::int32_t*>(v.data()),
                   {static_cast<py::ssize_t>(v.size())}, owner);
}

py::array view(const std::vector<Eigen::Vector3d>& v, py::handle owner) {
  return rows_view(v, 3, owner);
}

py::array view(const std::vector<Eigen::Vector4d>& v, py::handle owner) {
  return rows_view(v, 4, owner);
}

py::array view(const std::vector<std::array<double, 4>>& v, py::handle owner) {
  return rows_view(v, 4, owner);
}

py::array view(const Eigen::VectorXd& v, py::handle owner) {
  return make_view(v.size() > 0 ? v.data() : nullptr, {static_cast<py::ssize_t>(v.size())}, owner);
}

py::array owned(std::vector<double> v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return read_only(std::move(a));
}

py::array owned(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int j = 0; j < 3; ++j) m(static_cast<py::ssize_t>(i), j) = v[i][j];
  }
  return read_only(std::move(a));
}

}  // namespace skyrelay::python
