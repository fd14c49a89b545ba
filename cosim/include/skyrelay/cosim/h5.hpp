#pragma once
// A small HDF5 file layer with no HDF5 types in sight: the only place in skyrelay
// that includes hdf5.h is cosim/src/h5.cpp. Every handle is RAII-owned.
//
// Writing is atomic: H5Writer writes to a temporary file beside the target and
// commit() renames it into place; a writer destroyed without commit() removes its
// temporary file, so a failed run never leaves a half-written log.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace skyrelay::cosim {

/// I/O failure or malformed file. what() names the file and the object.
class H5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a file holds where a value is missing (an idle slot's SNR, padding, a failed
/// instance): no file skyrelay writes holds NaN or Inf. Datasets that may hold it say so with
/// a `_FillValue` attribute of this value (the netCDF convention, which xarray masks).
inline constexpr double kMissingValue = -9999.0;

/// Layout of one dataset. dims.size() is the rank (1 to 8, row-major).
struct DatasetSpec {
  std::vector<std::uint64_t> dims;
  std::string units;         ///< written as the `units` attribute ("1" for dimensionless)
  bool time_series = false;  ///< chunked along dim 0 and deflate-compressed
  std::string description;   ///< optional `description` attribute
  /// NaN in the data marks a missing value: written as kMissingValue, with `_FillValue`.
  /// Without it any NaN, and always any Inf, is refused (H5Error): a bug, not a result.
  bool missing_allowed = false;
};

class H5Writer {
 public:
  /// Prepares to write `final_path`; data goes to a temporary file in the same folder.
  explicit H5Writer(const std::filesystem::path& final_path);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  /// Datasets; `path` like "/plan/position_m"; parent groups are created as needed.
  /// data.size() must equal the product of spec.dims. Doubles must be finite (see
  /// DatasetSpec::missing_allowed); H5Error names the dataset and index otherwise.
  void write(const std::string& path, std::span<const double> data, const DatasetSpec& spec);
  void write(const std::string& path, std::span<const std::int32_t> data, const DatasetSpec& spec);
  void write(const std::string& path, std::span<const std::uint64_t> data, const DatasetSpec& spec);
  /// Variable-length UTF-8 strings (h5py: bytes, or str through .asstr(); MATLAB: cell).
  void write_strings(const std::string& path, std::span<const std::string> data,
                     const DatasetSpec& spec);
  /// Makes the rank-1 dataset `scale_path` a dimension scale (named by its last path
  /// component) and attaches it to dimension `dim` of `dataset_path` (HDF5 DS API).
  void attach_scale(const std::string& dataset_path, unsigned dim, const std::string& scale_path);

  /// Attributes on a group or dataset ("/" for the root); the object must exist
  /// (groups are created on demand). A double attribute must be finite (H5Error).
  void attr(const std::string& object_path, const std::string& name, double value);
  void attr(const std::string& object_path, const std::string& name, std::int64_t value);
  void attr(const std::string& object_path, const std::string& name, const std::string& value);

  /// Flushes, closes and renames the temporary file to the final path.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Closes every open HDF5 object and the library itself (H5close), which the library
/// otherwise does at process exit. On some malformed files libhdf5 1.10 reads without fault
/// but crashes there; a probe that reads such a file in a child process (app's
/// refuse_log_that_faults_the_reader) calls this at its end so that the fault shows in the
/// child. The library reopens on next use.
void h5_close_library();

/// Read access to any HDF5 file (ours, or one written by h5py/MATLAB). Opened read-only, a
/// file's objects are looked up once per path and the last few stay open, so one reader is
/// for one thread at a time (as libhdf5 itself).
class H5Reader {
 public:
  explicit H5Reader(const std::filesystem::path& path);
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  bool exists(const std::string& path) const;
  /// True if `path` names a group ("/" included); false if missing or a dataset.
  bool is_group(const std::string& path) const;
  std::vector<std::uint64_t> dims(const std::string& path) const;
  /// Doubles; values equal to the dataset's `_FillValue` attribute, if it has one, come back
  /// as NaN (missing), so a reader sees what the writer was given.
  std::vector<double> read_double(const std::string& path) const;
  std::vector<std::int32_t> read_int(const std::string& path) const;
  std::vector<std::uint64_t> read_uint64(const std::string& path) const;
  /// A fixed- or variable-length string dataset, padding dropped.
  std::vector<std::string> read_strings(const std::string& path) const;
  bool has_attr(const std::string& object_path, const std::string& name) const;
  double attr_double(const std::string& object_path, const std::string& name) const;
  std::int64_t attr_int(const std::string& object_path, const std::string& name) const;
  std::string attr_string(const std::string& object_path, const std::string& name) const;
  /// Names of the members of a group, sorted.
  std::vector<std::string> list(const std::string& group_path) const;
  /// The identity of the object `path` names, the same through every hard link to it (a
  /// group linked into itself is met again under a longer path: a cycle).
  std::string object_id(const std::string& path) const;
  /// Names of the attributes of a group or dataset, sorted.
  std::vector<std::string> attr_names(const std::string& object_path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skyrelay::cosim
