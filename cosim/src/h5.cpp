// The only translation unit that includes hdf5.h (see h5.hpp).
//
// Conventions:
// - Every hid_t lives in a Handle<> of its kind, so a throw anywhere closes what was opened.
// - Each public entry point silences HDF5's automatic error printing for its own duration
//   (and restores the caller's setting afterwards) and reports failures as H5Error
//   "<file>: <object>: <what> (<innermost HDF5 message>)".
// - Datasets are row-major with the dims given, exactly as h5py/numpy see them; MATLAB's
//   h5read shows them transposed (it is column-major), which is expected, not a bug.
// - Strings are fixed-length, NUL-terminated UTF-8 (size = bytes + 1): h5py, MATLAB
//   h5readatt and plain C readers all handle that without variable-length machinery.
// - Files use the HDF5 1.8 object format (libver bounds V18..V18): it allows "dense"
//   attribute storage, which HDF5 switches to by itself for attributes over 64 KiB (the
//   resolved scenario YAML), and stays readable by any HDF5 >= 1.8 (old MATLAB included).

#include "skyrelay/cosim/h5.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <hdf5_hl.h>  // dimension scales (H5DS)
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <string_view>
#include <system_error>
#include <utility>

#include "skyrelay/common/stale.hpp"

namespace skyrelay::cosim {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// RAII handles: one type per kind of identifier, each closed by its own H5*close.

template <herr_t (*Close)(hid_t)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) noexcept : id_(id) {}
  ~Handle() { (void)close(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      (void)close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
    }
    return *this;
  }

  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  /// Closes now; returns the H5*close status so callers that care (the file) can check it.
  herr_t close() noexcept {
    herr_t status = 0;
    if (valid()) status = Close(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
};

using FileHandle = Handle<H5Fclose>;
using GroupHandle = Handle<H5Gclose>;
using DatasetHandle = Handle<H5Dclose>;
using DataspaceHandle = Handle<H5Sclose>;
using DatatypeHandle = Handle<H5Tclose>;
using AttributeHandle = Handle<H5Aclose>;
using PlistHandle = Handle<H5Pclose>;
using ObjectHandle = Handle<H5Oclose>;  // a group or dataset opened by path via H5Oopen

// ---------------------------------------------------------------------------------------
// Errors.

/// Turns off HDF5's stderr error printing for this thread while alive; we report errors
/// ourselves. Restores whatever the application had set, so we never change global state.
class QuietErrors {
 public:
  QuietErrors() noexcept {
    saved_ok_ = H5Eget_auto2(H5E_DEFAULT, &func_, &data_) >= 0;
    (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietErrors() {
    if (saved_ok_) (void)H5Eset_auto2(H5E_DEFAULT, func_, data_);
  }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
  bool saved_ok_ = false;
};

/// The innermost message of the current HDF5 error stack (the most specific one, e.g.
/// "name already exists"), or "" if the stack is empty.
std::string hdf5_detail() {
  std::string detail;
  // An HDF5 callback: nothing may propagate out of it.
  auto visit = [](unsigned n, const H5E_error2_t* err, void* out) noexcept -> herr_t {
    try {
      if (n == 0 && err != nullptr && err->desc != nullptr) {
        *static_cast<std::string*>(out) = err->desc;
      }
    } catch (...) {
      // Out of memory while describing an error: report without the detail.
    }
    return 0;
  };
  (void)H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, visit, &detail);
  return detail;
}

/// Names the file (and object) in every message.
struct Where {
  std::string file;

  [[noreturn]] void fail(std::string_view object, std::string_view what) const {
    std::string msg = file;
    if (!object.empty()) msg.append(": ").append(object);
    msg.append(": ").append(what);
    throw H5Error(msg);
  }
  /// As fail(), after an HDF5 call failed: appends HDF5's own reason.
  [[noreturn]] void fail_h5(std::string_view object, std::string_view what) const {
    const std::string detail = hdf5_detail();
    if (detail.empty()) fail(object, what);
    fail(object, std::string(what) + " (" + detail + ")");
  }
  /// Checks an HDF5 status or id (negative = failure).
  template <typename T>
  T check(T result, std::string_view object, std::string_view what) const {
    if (result < 0) fail_h5(object, what);
    return result;
  }
};

// ---------------------------------------------------------------------------------------
// Paths.

/// "/a//b/" -> {"a", "b"}; "/" and "" -> {} (the root).
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    if (end > start) parts.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return parts;
}

std::string join_path(const std::vector<std::string>& parts, std::size_t count) {
  std::string out;
  for (std::size_t i = 0; i < count; ++i) out.append("/").append(parts[i]);
  return out.empty() ? "/" : out;
}

std::string normalize(const std::string& path) {
  const auto parts = split_path(path);
  return join_path(parts, parts.size());
}

/// Link access that refuses to follow external links. skyrelay writes none, and following one
/// opens whatever file it names: a crafted log could point `info` at a FIFO, which blocks
/// for ever, or at any other file.
hid_t no_external_links() {
  static const hid_t lapl = [] {
    const hid_t p = H5Pcreate(H5P_LINK_ACCESS);
    const auto refuse = [](const char*, const char*, const char*, const char*, unsigned*, hid_t,
                           void*) noexcept -> herr_t { return -1; };
    if (p >= 0 && H5Pset_elink_cb(p, refuse, nullptr) < 0) {
      (void)H5Pclose(p);
      return hid_t{H5I_INVALID_HID};
    }
    return p;
  }();
  return lapl >= 0 ? lapl : H5P_DEFAULT;
}

/// True if `path` names an existing object, reached without an external link. Walks the path
/// one link at a time because H5Lexists fails (rather than answering false) when a parent is
/// missing or not a group. Every reader and writer access by path checks this first.
/// True if the link `path` (its parent a group) names an object in this file. A dangling soft
/// link, or an external one, exists as a link but names no object here.
bool link_names_object(hid_t file, const std::string& path) {
  const hid_t lapl = no_external_links();
  return H5Lexists(file, path.c_str(), lapl) > 0 && H5Oexists_by_name(file, path.c_str(), lapl) > 0;
}

bool object_exists(hid_t file, const std::string& path) {
  const hid_t lapl = no_external_links();
  const auto parts = split_path(path);
  for (std::size_t i = 1; i <= parts.size(); ++i) {
    const std::string prefix = join_path(parts, i);
    if (!link_names_object(file, prefix)) return false;
    if (i < parts.size()) {
      ObjectHandle parent(H5Oopen(file, prefix.c_str(), lapl));
      if (!parent.valid() || H5Iget_type(parent.get()) != H5I_GROUP) return false;
    }
  }
  return true;
}

/// The first proper prefix of `path` that exists but is not a group ("" if none): such a
/// parent makes creation fail with an obscure HDF5 message, so we name it instead.
std::string blocking_parent(hid_t file, const std::string& path) {
  const auto parts = split_path(path);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    const std::string prefix = join_path(parts, i);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return "";  // created on demand
    ObjectHandle parent(H5Oopen(file, prefix.c_str(), H5P_DEFAULT));
    if (!parent.valid() || H5Iget_type(parent.get()) != H5I_GROUP) return prefix;
  }
  return "";
}

/// Link creation that makes missing parent groups and stores names as UTF-8.
PlistHandle make_lcpl(const Where& where, const std::string& path) {
  PlistHandle lcpl(where.check(H5Pcreate(H5P_LINK_CREATE), path, "cannot create property list"));
  where.check(H5Pset_create_intermediate_group(lcpl.get(), 1), path,
              "cannot enable intermediate groups");
  where.check(H5Pset_char_encoding(lcpl.get(), H5T_CSET_UTF8), path, "cannot set UTF-8 names");
  return lcpl;
}

// ---------------------------------------------------------------------------------------
// Attributes and strings.

/// Variable-length UTF-8 strings: h5py returns them as str (fixed-length ones come back as
/// bytes) and MATLAB's h5read / h5readatt as char arrays or cells.
DatatypeHandle make_string_type(const Where& where, const std::string& object) {
  DatatypeHandle type(where.check(H5Tcopy(H5T_C_S1), object, "cannot create string type"));
  where.check(H5Tset_size(type.get(), H5T_VARIABLE), object, "cannot size string type");
  where.check(H5Tset_cset(type.get(), H5T_CSET_UTF8), object, "cannot set UTF-8");
  return type;
}

/// Writes a scalar attribute, replacing one of the same name.
void write_attr(const Where& where, hid_t obj, const std::string& object, const std::string& name,
                hid_t file_type, hid_t mem_type, const void* value) {
  const std::string what = "attribute '" + name + "'";
  const htri_t present = where.check(H5Aexists(obj, name.c_str()), object, "cannot query " + what);
  if (present > 0) {
    where.check(H5Adelete(obj, name.c_str()), object, "cannot replace " + what);
  }
  DataspaceHandle space(where.check(H5Screate(H5S_SCALAR), object, "cannot create dataspace"));
  PlistHandle acpl(
      where.check(H5Pcreate(H5P_ATTRIBUTE_CREATE), object, "cannot create property list"));
  where.check(H5Pset_char_encoding(acpl.get(), H5T_CSET_UTF8), object, "cannot set UTF-8 names");
  AttributeHandle attr(
      where.check(H5Acreate2(obj, name.c_str(), file_type, space.get(), acpl.get(), H5P_DEFAULT),
                  object, "cannot create " + what));
  where.check(H5Awrite(attr.get(), mem_type, value), object, "cannot write " + what);
}

void write_string_attr(const Where& where, hid_t obj, const std::string& object,
                       const std::string& name, const std::string& value) {
  const DatatypeHandle type = make_string_type(where, object);
  const char* raw = value.c_str();
  write_attr(where, obj, object, name, type.get(), type.get(), &raw);
}

/// Frees what HDF5 allocated for a variable-length read (H5Treclaim only links from 1.12).
void reclaim_vlen(hid_t mem_type, hid_t space, void* buf) noexcept {
#if H5_VERSION_GE(1, 12, 0)
  (void)H5Treclaim(mem_type, space, H5P_DEFAULT, buf);
#else
  (void)H5Dvlen_reclaim(mem_type, space, H5P_DEFAULT, buf);
#endif
}

bool is_numeric(hid_t type) {
  const H5T_class_t cls = H5Tget_class(type);
  return cls == H5T_INTEGER || cls == H5T_FLOAT;
}

// ---------------------------------------------------------------------------------------
// Dataset layout.

template <typename T>
struct TypeTraits;
template <>
struct TypeTraits<double> {
  static hid_t file_type() { return H5T_IEEE_F64LE; }
  static hid_t mem_type() { return H5T_NATIVE_DOUBLE; }
};
template <>
struct TypeTraits<std::int32_t> {
  static hid_t file_type() { return H5T_STD_I32LE; }
  static hid_t mem_type() { return H5T_NATIVE_INT32; }
};
template <>
struct TypeTraits<std::uint64_t> {
  static hid_t file_type() { return H5T_STD_U64LE; }
  static hid_t mem_type() { return H5T_NATIVE_UINT64; }
};

// Chunks of at most 4096 rows and 1 MiB: small enough to stay inside HDF5's default 1 MiB
// per-dataset chunk cache and to let readers slice a time window cheaply, big enough for
// deflate to do well and to keep the chunk index small.
constexpr hsize_t kMaxChunkRows = 4096;
constexpr hsize_t kMaxChunkBytes = hsize_t{1} << 20;
constexpr unsigned kDeflateLevel = 4;

/// Dataset creation properties: contiguous for plain data; for time series, chunked along
/// dim 0 with shuffle + deflate. Time series get an unlimited dim 0 (so zero-length series
/// are legal - a fixed dim of 0 cannot hold a non-empty chunk - and tools may append).
PlistHandle make_dcpl(const Where& where, const std::string& path, const std::vector<hsize_t>& dims,
                      std::size_t elem_bytes, bool time_series, std::vector<hsize_t>& maxdims) {
  PlistHandle dcpl(where.check(H5Pcreate(H5P_DATASET_CREATE), path, "cannot create property list"));
  maxdims = dims;
  if (!time_series) return dcpl;

  maxdims[0] = H5S_UNLIMITED;
  std::vector<hsize_t> chunk(dims.size());
  hsize_t row_bytes = elem_bytes;
  for (std::size_t i = 1; i < dims.size(); ++i) {
    // Whole rows per chunk; an empty other dim also needs an unlimited max and chunk 1.
    if (dims[i] == 0) maxdims[i] = H5S_UNLIMITED;
    chunk[i] = std::max<hsize_t>(dims[i], 1);
    row_bytes *= chunk[i];
  }
  hsize_t rows = std::clamp<hsize_t>(kMaxChunkBytes / row_bytes, 1, kMaxChunkRows);
  if (dims[0] > 0) rows = std::min(rows, dims[0]);  // a short series needs no bigger chunk
  chunk[0] = rows;

  where.check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), path,
              "cannot set chunking");
  // Shuffle first: grouping the bytes of slowly varying doubles is what makes deflate pay.
  where.check(H5Pset_shuffle(dcpl.get()), path, "cannot enable shuffle");
  where.check(H5Pset_deflate(dcpl.get(), kDeflateLevel), path, "cannot enable deflate");
  return dcpl;
}

}  // namespace

// =======================================================================================
// H5Writer

namespace {

/// Removes the temporary files a killed writer of `final_path` left behind: regular files
/// named .NAME.tmp.PID.N whose process no longer exists. Links and live writers' files are
/// left alone; best effort, since a folder we cannot list will fail the write anyway.
void remove_stale_temps(const fs::path& final_path) {
  const std::string prefix = "." + final_path.filename().string() + ".tmp.";
  const fs::path parent =
      final_path.parent_path().empty() ? fs::path(".") : final_path.parent_path();
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::optional<long> pid = pid_after_prefix(name, prefix, '.');
    if (!pid || name.find_first_not_of("0123456789.", prefix.size()) != std::string::npos) {
      continue;  // not .NAME.tmp.PID.N
    }
    if (*pid == ::getpid() || !process_gone(*pid)) continue;  // alive or unknown
    std::error_code type_ec;
    if (!fs::is_regular_file(fs::symlink_status(it->path(), type_ec))) continue;
    fs::remove(it->path(), type_ec);
  }
}

}  // namespace

struct H5Writer::Impl {
  Where where;
  fs::path final_path;
  fs::path temp_path;
  FileHandle file;
  bool created = false;  // the temp file is ours to delete
  bool committed = false;

  ~Impl() {
    // Also runs when the H5Writer constructor throws, so it cleans up there too. The file is
    // in memory, so closing it cannot fail on the disk.
    QuietErrors quiet;
    (void)file.close();
    if (created && !committed) {
      std::error_code ec;
      fs::remove(temp_path, ec);  // best effort: a destructor must not throw
    }
  }

  /// Writes the in-memory file's image to temp_path (created exclusively, never through a
  /// link), synced; on any failure the partial temp file is removed and Where::fail names
  /// the errno (a full disk: "No space left on device").
  void write_image(const std::vector<unsigned char>& image) {
    const int fd =
        ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) where.fail("", "cannot create " + temp_path.string() + ": " + std::strerror(errno));
    created = true;
    std::size_t done = 0;
    int err = 0;
    while (done < image.size()) {
      const ssize_t n = ::write(fd, image.data() + done, image.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        err = n < 0 ? errno : EIO;
        break;
      }
      done += static_cast<std::size_t>(n);
    }
    if (err == 0 && ::fsync(fd) != 0) err = errno;
    if (::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) {
      std::error_code ec;
      fs::remove(temp_path, ec);
      created = false;
      where.fail("", "cannot write " + std::to_string(image.size()) + " bytes to " +
                         temp_path.string() + ": " + std::strerror(err));
    }
  }

  void require_open(const std::string& object) const {
    if (committed) where.fail(object, "writer already committed");
    if (!file.valid()) where.fail(object, "file is not open");
  }

  void require_parents(const std::string& path) const {
    const std::string parent = blocking_parent(file.get(), path);
    if (!parent.empty()) where.fail(path, "parent " + parent + " is not a group");
  }

  template <typename T>
  void write(const std::string& path, std::span<const T> data, const DatasetSpec& spec);
  /// Common part of every dataset write: checks, creation; returns the open dataset.
  DatasetHandle create(const std::string& path, std::uint64_t count, const DatasetSpec& spec,
                       hid_t file_type, std::size_t elem_bytes);

  /// Opens the group or dataset at `path`, creating a group (and its parents) if missing.
  ObjectHandle open_or_create(const std::string& path) {
    if (path != "/" && !object_exists(file.get(), path)) {
      require_parents(path);
      const PlistHandle lcpl = make_lcpl(where, path);
      GroupHandle group(
          where.check(H5Gcreate2(file.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                      path, "cannot create group"));
    }
    return ObjectHandle(
        where.check(H5Oopen(file.get(), path.c_str(), H5P_DEFAULT), path, "cannot open object"));
  }
};

H5Writer::H5Writer(const fs::path& final_path) : impl_(std::make_unique<Impl>()) {
  QuietErrors quiet;
  Impl& m = *impl_;
  m.where.file = final_path.string();
  m.final_path = final_path;
  if (!final_path.has_filename()) m.where.fail("", "not a file path");

  const fs::path parent = final_path.parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) m.where.fail("", "cannot create folder " + parent.string() + ": " + ec.message());
  }
  remove_stale_temps(final_path);
  // Same folder as the target, so the final rename() never crosses file systems; pid and
  // counter keep concurrent writers (processes or threads) from colliding.
  static std::atomic<unsigned> counter{0};
  // A random part too, so no other user can guess (and plant) the name ahead of us.
  std::random_device rd;
  m.temp_path =
      parent / ("." + final_path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                std::to_string(counter++) + "." + std::to_string(rd()));

  PlistHandle fapl(m.where.check(H5Pcreate(H5P_FILE_ACCESS), "", "cannot create property list"));
  m.where.check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18), "",
                "cannot set file format");
  // The file is built in memory and written to disk by commit() with plain write(): HDF5
  // never meets a full disk, whose failed flush leaves a handle that crashes the library at
  // exit. Logs are bounded at load (scenario WorkLimits), so memory is too.
  m.where.check(H5Pset_fapl_core(fapl.get(), std::size_t{1} << 20, /*backing_store=*/0), "",
                "cannot set the in-memory driver");
  m.file =
      FileHandle(H5Fcreate(m.temp_path.string().c_str(), H5F_ACC_EXCL, H5P_DEFAULT, fapl.get()));
  if (!m.file.valid()) {
    m.where.fail_h5("", "cannot create the file in memory");
  }
}

H5Writer::~H5Writer() = default;

DatasetHandle H5Writer::Impl::create(const std::string& path, std::uint64_t data_size,
                                     const DatasetSpec& spec, hid_t file_type,
                                     std::size_t elem_bytes) {
  require_open(path);
  if (path == "/") where.fail(path, "not a dataset path");
  if (spec.dims.empty() || spec.dims.size() > 8) {
    where.fail(path, "rank must be 1 to 8, got " + std::to_string(spec.dims.size()));
  }
  std::vector<hsize_t> dims(spec.dims.begin(), spec.dims.end());
  std::uint64_t count = 1;
  for (const std::uint64_t d : spec.dims) {
    if (d != 0 && count > UINT64_MAX / d) where.fail(path, "dims overflow");
    count *= d;
  }
  if (count != data_size) {
    where.fail(path, "dims hold " + std::to_string(count) + " values but " +
                         std::to_string(data_size) + " were given");
  }
  if (object_exists(file.get(), path)) where.fail(path, "already exists");
  require_parents(path);

  std::vector<hsize_t> maxdims;
  const PlistHandle dcpl = make_dcpl(where, path, dims, elem_bytes, spec.time_series, maxdims);
  DataspaceHandle space(
      where.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
                  path, "cannot create dataspace"));
  const PlistHandle lcpl = make_lcpl(where, path);
  DatasetHandle dset(where.check(H5Dcreate2(file.get(), path.c_str(), file_type, space.get(),
                                            lcpl.get(), dcpl.get(), H5P_DEFAULT),
                                 path, "cannot create dataset"));
  write_string_attr(where, dset.get(), path, "units", spec.units);
  if (!spec.description.empty()) {
    write_string_attr(where, dset.get(), path, "description", spec.description);
  }
  return dset;
}

template <typename T>
void H5Writer::Impl::write(const std::string& raw_path, std::span<const T> data,
                           const DatasetSpec& spec) {
  const std::string path = normalize(raw_path);
  const DatasetHandle dset = create(path, data.size(), spec, TypeTraits<T>::file_type(), sizeof(T));
  if (!data.empty()) {
    where.check(
        H5Dwrite(dset.get(), TypeTraits<T>::mem_type(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()),
        path, "cannot write dataset");
  }
}

void H5Writer::write(const std::string& path, std::span<const double> data,
                     const DatasetSpec& spec) {
  QuietErrors quiet;
  // Checked where it is written: a NaN or Inf in a log is a bug upstream, not a result.
  std::vector<double> filled;
  for (std::size_t i = 0; i < data.size(); ++i) {
    if (std::isfinite(data[i])) continue;
    if (!spec.missing_allowed || !std::isnan(data[i])) {
      impl_->where.fail(normalize(path), "refusing to write a non-finite value (" +
                                             std::to_string(data[i]) + " at index " +
                                             std::to_string(i) + ")");
    }
    if (filled.empty()) filled.assign(data.begin(), data.end());
    filled[i] = kMissingValue;
  }
  impl_->write(path, filled.empty() ? data : std::span<const double>(filled), spec);
  if (spec.missing_allowed) attr(path, "_FillValue", kMissingValue);
}

void H5Writer::write(const std::string& path, std::span<const std::int32_t> data,
                     const DatasetSpec& spec) {
  QuietErrors quiet;
  impl_->write(path, data, spec);
}

void H5Writer::write(const std::string& path, std::span<const std::uint64_t> data,
                     const DatasetSpec& spec) {
  QuietErrors quiet;
  impl_->write(path, data, spec);
}

void H5Writer::write_strings(const std::string& raw_path, std::span<const std::string> data,
                             const DatasetSpec& spec) {
  QuietErrors quiet;
  Impl& m = *impl_;
  const std::string path = normalize(raw_path);
  const DatatypeHandle type = make_string_type(m.where, path);
  const DatasetHandle dset = m.create(path, data.size(), spec, type.get(), sizeof(char*));
  if (data.empty()) return;
  std::vector<const char*> raw(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) raw[i] = data[i].c_str();
  m.where.check(H5Dwrite(dset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), path,
                "cannot write dataset");
}

void H5Writer::attach_scale(const std::string& raw_dataset, unsigned dim,
                            const std::string& raw_scale) {
  QuietErrors quiet;
  Impl& m = *impl_;
  const std::string path = normalize(raw_dataset);
  const std::string scale_path = normalize(raw_scale);
  m.require_open(path);
  if (!object_exists(m.file.get(), path)) m.where.fail(path, "no such dataset");
  if (!object_exists(m.file.get(), scale_path)) m.where.fail(scale_path, "no such dataset");
  const DatasetHandle dset(m.where.check(H5Dopen2(m.file.get(), path.c_str(), H5P_DEFAULT), path,
                                         "cannot open dataset"));
  const DatasetHandle scale(m.where.check(H5Dopen2(m.file.get(), scale_path.c_str(), H5P_DEFAULT),
                                          scale_path, "cannot open dataset"));
  if (m.where.check(H5DSis_scale(scale.get()), scale_path, "cannot query dimension scale") <= 0) {
    const auto parts = split_path(scale_path);
    m.where.check(H5DSset_scale(scale.get(), parts.back().c_str()), scale_path,
                  "cannot make a dimension scale");
  }
  m.where.check(H5DSattach_scale(dset.get(), scale.get(), dim), path,
                "cannot attach dimension scale " + scale_path);
}

void H5Writer::attr(const std::string& object_path, const std::string& name, double value) {
  QuietErrors quiet;
  const std::string path = normalize(object_path);
  if (!std::isfinite(value)) {
    impl_->where.fail(path, "refusing to write a non-finite attribute " + name + " (" +
                                std::to_string(value) + ")");
  }
  impl_->require_open(path);
  const ObjectHandle obj = impl_->open_or_create(path);
  write_attr(impl_->where, obj.get(), path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void H5Writer::attr(const std::string& object_path, const std::string& name, std::int64_t value) {
  QuietErrors quiet;
  const std::string path = normalize(object_path);
  impl_->require_open(path);
  const ObjectHandle obj = impl_->open_or_create(path);
  write_attr(impl_->where, obj.get(), path, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

void H5Writer::attr(const std::string& object_path, const std::string& name,
                    const std::string& value) {
  QuietErrors quiet;
  const std::string path = normalize(object_path);
  impl_->require_open(path);
  const ObjectHandle obj = impl_->open_or_create(path);
  write_string_attr(impl_->where, obj.get(), path, name, value);
}

void H5Writer::commit() {
  QuietErrors quiet;
  Impl& m = *impl_;
  m.require_open("");
  m.where.check(H5Fflush(m.file.get(), H5F_SCOPE_LOCAL), "", "cannot flush");
  // Every other handle is scoped to the call that opened it, so only the file is left.
  const ssize_t size =
      m.where.check(H5Fget_file_image(m.file.get(), nullptr, 0), "", "cannot size the file image");
  std::vector<unsigned char> image(static_cast<std::size_t>(size));
  m.where.check(H5Fget_file_image(m.file.get(), image.data(), image.size()), "",
                "cannot copy the file image");
  m.where.check(m.file.close(), "", "cannot close");
  m.write_image(image);
  // Verified whole before it replaces an older file: the written file opens again.
  {
    const hid_t check = H5Fopen(m.temp_path.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (check < 0 || H5Fclose(check) < 0) {
      std::error_code rm;
      fs::remove(m.temp_path, rm);
      m.where.fail("", "the file written does not open again as HDF5; the previous file is kept");
    }
  }
  std::error_code ec;
  fs::rename(m.temp_path, m.final_path, ec);  // atomic replace on POSIX
  if (ec) {
    m.where.fail("", "cannot rename " + m.temp_path.string() + " into place: " + ec.message());
  }
  m.committed = true;
}

// =======================================================================================
// H5Reader

struct H5Reader::Impl {
  Where where;
  FileHandle file;
  // Declared after `file`, so destroyed first: the objects close before the file.
  //
  // The file is open read-only, so what a path names cannot change while it is open: each
  // path is resolved once (object_exists' walk, link by link, costs a few HDF5 lookups per
  // component) and the last few objects stay open, because callers ask several things of
  // one object in a row (`info`: its shape, then its units and description).
  enum class Kind : std::uint8_t { missing, object, group };
  mutable std::map<std::string, Kind, std::less<>> kinds;
  struct Recent {
    std::string path;
    ObjectHandle object;
  };
  static constexpr std::size_t kRecentObjects = 4;
  mutable std::array<Recent, kRecentObjects> recent;
  mutable std::size_t next_recent = 0;

  /// What a normalized path names, reached without an external link (as object_exists).
  Kind kind(const std::string& path) const {
    if (path == "/") return Kind::group;
    if (const auto it = kinds.find(path); it != kinds.end()) return it->second;
    const std::size_t slash = path.rfind('/');
    const std::string parent = slash == 0 ? std::string("/") : path.substr(0, slash);
    Kind k = Kind::missing;
    if (kind(parent) == Kind::group && link_names_object(file.get(), path)) {
      ObjectHandle obj(H5Oopen(file.get(), path.c_str(), no_external_links()));
      if (obj.valid()) {
        k = H5Iget_type(obj.get()) == H5I_GROUP ? Kind::group : Kind::object;
        keep(path, std::move(obj));
      }
    }
    kinds.emplace(path, k);
    return k;
  }

  bool exists(const std::string& path) const { return kind(path) != Kind::missing; }

  void keep(const std::string& path, ObjectHandle obj) const {
    Recent& slot = recent[next_recent];
    next_recent = (next_recent + 1) % kRecentObjects;
    slot.object = std::move(obj);
    slot.path = path;
  }

  /// The open object a normalized path names (owned by the reader, valid until its next
  /// call); `missing` is the message if there is none.
  hid_t object(const std::string& path, std::string_view missing) const {
    if (!exists(path)) where.fail(path, missing);
    for (const Recent& r : recent) {
      if (r.object.valid() && r.path == path) return r.object.get();
    }
    ObjectHandle obj(where.check(H5Oopen(file.get(), path.c_str(), no_external_links()), path,
                                 "cannot open object"));
    const hid_t id = obj.get();
    keep(path, std::move(obj));
    return id;
  }

  hid_t open_dataset(const std::string& path) const {
    const hid_t id = object(path, "no such dataset");
    if (H5Iget_type(id) != H5I_DATASET) where.fail(path, "not a dataset");
    return id;
  }

  /// A dataset's values are read only if they are stored in this file as skyrelay stores
  /// them: no external raw-data file and no virtual dataset (either makes the library read
  /// another file the log names), no filter but shuffle and deflate (another would be a
  /// plugin loaded because a file asks for it).
  void require_plain_storage(hid_t dset, const std::string& path) const {
    const PlistHandle dcpl(
        where.check(H5Dget_create_plist(dset), path, "cannot get creation properties"));
    const H5D_layout_t layout = H5Pget_layout(dcpl.get());
    if (layout < 0) where.fail_h5(path, "cannot get the storage layout");
    if (layout == H5D_VIRTUAL) {
      where.fail(path,
                 "a virtual dataset (values mapped from other files); skyrelay reads only "
                 "values stored in the log itself");
    }
    if (where.check(H5Pget_external_count(dcpl.get()), path, "cannot get external storage") != 0) {
      where.fail(path,
                 "external storage (values kept in another file); skyrelay reads only "
                 "values stored in the log itself");
    }
    const int filters = where.check(H5Pget_nfilters(dcpl.get()), path, "cannot get filters");
    for (int i = 0; i < filters; ++i) {
      unsigned flags = 0, config = 0;
      std::size_t n_values = 0;
      const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags,
                                             &n_values, nullptr, 0, nullptr, &config);
      if (id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_DEFLATE) {
        where.fail(path, "filter " + std::to_string(id) +
                             " (skyrelay writes and reads only shuffle and deflate)");
      }
    }
  }

  AttributeHandle open_attr(const std::string& path, const std::string& name) const {
    const hid_t obj = object(path, "no such object");
    const std::string what = "attribute '" + name + "'";
    if (where.check(H5Aexists(obj, name.c_str()), path, "cannot query " + what) <= 0) {
      where.fail(path, "no " + what);
    }
    return AttributeHandle(
        where.check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), path, "cannot open " + what));
  }

  /// Any integer or float dataset, converted by HDF5 to `mem_type` (out-of-range values
  /// saturate, floats truncate toward zero when read as integers).
  template <typename T>
  std::vector<T> read(const std::string& raw_path, hid_t mem_type) const {
    const std::string path = normalize(raw_path);
    const hid_t dset = open_dataset(path);
    require_plain_storage(dset, path);
    const DatatypeHandle type(where.check(H5Dget_type(dset), path, "cannot get type"));
    if (!is_numeric(type.get())) where.fail(path, "dataset is not numeric");
    const DataspaceHandle space(where.check(H5Dget_space(dset), path, "cannot get space"));
    const hssize_t n =
        where.check(H5Sget_simple_extent_npoints(space.get()), path, "cannot get size");
    // A crafted file can claim far more data than it holds (unwritten chunks read as fill
    // values): refuse before allocating. Deflate expands at most about 1032:1.
    const double claimed_bytes = static_cast<double>(n) * sizeof(T);
    const auto stored_bytes = static_cast<double>(H5Dget_storage_size(dset));
    if (claimed_bytes > 64.0 * (1 << 20) && claimed_bytes > 1100.0 * stored_bytes) {
      where.fail(path, "claims " + std::to_string(n) + " values but stores only " +
                           std::to_string(static_cast<long long>(stored_bytes)) + " bytes");
    }
    std::vector<T> out(static_cast<std::size_t>(n));
    if (!out.empty()) {
      where.check(H5Dread(dset, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), path,
                  "cannot read dataset");
    }
    return out;
  }

  template <typename T>
  T read_numeric_attr(const std::string& raw_path, const std::string& name, hid_t mem_type) const {
    const std::string path = normalize(raw_path);
    const AttributeHandle attr = open_attr(path, name);
    const std::string what = "attribute '" + name + "'";
    const DatatypeHandle type(where.check(H5Aget_type(attr.get()), path, "cannot get type"));
    if (!is_numeric(type.get())) where.fail(path, what + " is not numeric");
    const DataspaceHandle space(where.check(H5Aget_space(attr.get()), path, "cannot get space"));
    // Scalar (ours, h5py) or a one-element array (MATLAB).
    if (H5Sget_simple_extent_npoints(space.get()) != 1) {
      where.fail(path, what + " is not a single value");
    }
    T value{};
    where.check(H5Aread(attr.get(), mem_type, &value), path, "cannot read " + what);
    return value;
  }
};

H5Reader::H5Reader(const fs::path& path) : impl_(std::make_unique<Impl>()) {
  QuietErrors quiet;
  impl_->where.file = path.string();
  std::error_code ec;
  // A clearer message than HDF5's for the common case; other failures (permissions, not
  // HDF5) are left to H5Fopen to describe.
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st) && !ec) impl_->where.fail("", "no such file");
  // A FIFO or device would block libhdf5's open for ever, or feed it without end.
  if (!ec && !fs::is_regular_file(st)) {
    impl_->where.fail("", "not a regular file (a folder, device or pipe?)");
  }
  impl_->file = FileHandle(H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!impl_->file.valid()) impl_->where.fail_h5("", "cannot open as HDF5");
}

H5Reader::~H5Reader() {
  QuietErrors quiet;
  impl_.reset();
}

bool H5Reader::exists(const std::string& path) const {
  QuietErrors quiet;
  return impl_->exists(normalize(path));
}

bool H5Reader::is_group(const std::string& raw_path) const {
  QuietErrors quiet;
  return impl_->kind(normalize(raw_path)) == Impl::Kind::group;
}

std::vector<std::uint64_t> H5Reader::dims(const std::string& raw_path) const {
  QuietErrors quiet;
  const Where& where = impl_->where;
  const std::string path = normalize(raw_path);
  const DataspaceHandle space(
      where.check(H5Dget_space(impl_->open_dataset(path)), path, "cannot get space"));
  const int rank = where.check(H5Sget_simple_extent_ndims(space.get()), path, "cannot get rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));  // rank 0 (scalar) -> {}
  where.check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), path,
              "cannot get dims");
  return {dims.begin(), dims.end()};
}

std::vector<double> H5Reader::read_double(const std::string& path) const {
  QuietErrors quiet;
  std::vector<double> v = impl_->read<double>(path, H5T_NATIVE_DOUBLE);
  if (has_attr(path, "_FillValue")) {
    const double fill = attr_double(path, "_FillValue");
    for (double& x : v) {
      if (x == fill) x = std::numeric_limits<double>::quiet_NaN();
    }
  }
  return v;
}

std::vector<std::int32_t> H5Reader::read_int(const std::string& path) const {
  QuietErrors quiet;
  return impl_->read<std::int32_t>(path, H5T_NATIVE_INT32);
}

std::vector<std::uint64_t> H5Reader::read_uint64(const std::string& path) const {
  QuietErrors quiet;
  return impl_->read<std::uint64_t>(path, H5T_NATIVE_UINT64);
}

std::vector<std::string> H5Reader::read_strings(const std::string& raw_path) const {
  QuietErrors quiet;
  const Where& where = impl_->where;
  const std::string path = normalize(raw_path);
  const hid_t dset = impl_->open_dataset(path);
  impl_->require_plain_storage(dset, path);
  const DatatypeHandle type(where.check(H5Dget_type(dset), path, "cannot get type"));
  if (H5Tget_class(type.get()) != H5T_STRING) where.fail(path, "dataset is not strings");
  const DataspaceHandle space(where.check(H5Dget_space(dset), path, "cannot get space"));
  const auto n = static_cast<std::size_t>(
      where.check(H5Sget_simple_extent_npoints(space.get()), path, "cannot get size"));
  std::vector<std::string> out(n);
  if (n == 0) return out;
  const H5T_cset_t cset = H5Tget_cset(type.get());
  DatatypeHandle mem(where.check(H5Tcopy(H5T_C_S1), path, "cannot create string type"));
  where.check(H5Tset_cset(mem.get(), cset), path, "cannot set charset");
  if (where.check(H5Tis_variable_str(type.get()), path, "cannot get type") > 0) {
    where.check(H5Tset_size(mem.get(), H5T_VARIABLE), path, "cannot size string type");
    std::vector<char*> raw(n, nullptr);
    where.check(H5Dread(dset, mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()), path,
                "cannot read dataset");
    try {
      for (std::size_t i = 0; i < n; ++i) out[i] = raw[i] != nullptr ? raw[i] : "";
    } catch (...) {
      reclaim_vlen(mem.get(), space.get(), raw.data());
      throw;
    }
    reclaim_vlen(mem.get(), space.get(), raw.data());
    return out;
  }
  const std::size_t width = H5Tget_size(type.get());
  if (width == 0) where.fail_h5(path, "cannot get string size");
  where.check(H5Tset_size(mem.get(), width), path, "cannot size string type");
  where.check(H5Tset_strpad(mem.get(), H5T_STR_NULLPAD), path, "cannot set string padding");
  std::vector<char> buf(n * width, '\0');
  where.check(H5Dread(dset, mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), path,
              "cannot read dataset");
  for (std::size_t i = 0; i < n; ++i) {
    const char* p = buf.data() + i * width;
    out[i].assign(p, strnlen(p, width));
  }
  return out;
}

bool H5Reader::has_attr(const std::string& raw_path, const std::string& name) const {
  QuietErrors quiet;
  const std::string path = normalize(raw_path);
  if (!impl_->exists(path)) return false;
  try {
    return H5Aexists(impl_->object(path, "no such object"), name.c_str()) > 0;
  } catch (const H5Error&) {
    return false;  // exists, but cannot be opened
  }
}

double H5Reader::attr_double(const std::string& path, const std::string& name) const {
  QuietErrors quiet;
  return impl_->read_numeric_attr<double>(path, name, H5T_NATIVE_DOUBLE);
}

std::int64_t H5Reader::attr_int(const std::string& path, const std::string& name) const {
  QuietErrors quiet;
  return impl_->read_numeric_attr<std::int64_t>(path, name, H5T_NATIVE_INT64);
}

std::string H5Reader::attr_string(const std::string& raw_path, const std::string& name) const {
  QuietErrors quiet;
  const Where& where = impl_->where;
  const std::string path = normalize(raw_path);
  const std::string what = "attribute '" + name + "'";
  const AttributeHandle attr = impl_->open_attr(path, name);
  const DatatypeHandle type(where.check(H5Aget_type(attr.get()), path, "cannot get type"));
  if (H5Tget_class(type.get()) != H5T_STRING) where.fail(path, what + " is not a string");
  const DataspaceHandle space(where.check(H5Aget_space(attr.get()), path, "cannot get space"));
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    where.fail(path, what + " is not a single string");
  }
  const H5T_cset_t cset = H5Tget_cset(type.get());

  if (where.check(H5Tis_variable_str(type.get()), path, "cannot get type") > 0) {
    // Variable length (h5py's default for str): HDF5 allocates, we must reclaim.
    DatatypeHandle mem(where.check(H5Tcopy(H5T_C_S1), path, "cannot create string type"));
    where.check(H5Tset_size(mem.get(), H5T_VARIABLE), path, "cannot size string type");
    where.check(H5Tset_cset(mem.get(), cset), path, "cannot set charset");
    char* raw = nullptr;
    where.check(H5Aread(attr.get(), mem.get(), &raw), path, "cannot read " + what);
    std::string out;
    try {
      if (raw != nullptr) out = raw;
    } catch (...) {
      reclaim_vlen(mem.get(), space.get(), &raw);
      throw;
    }
    reclaim_vlen(mem.get(), space.get(), &raw);
    return out;
  }

  // Fixed length: read the raw bytes, then drop the padding (NUL or, for Fortran-style
  // SPACEPAD strings, trailing blanks). A fixed string thus cannot end in a kept NUL.
  const std::size_t size = H5Tget_size(type.get());
  if (size == 0) where.fail_h5(path, "cannot get size of " + what);
  DatatypeHandle mem(where.check(H5Tcopy(H5T_C_S1), path, "cannot create string type"));
  where.check(H5Tset_size(mem.get(), size), path, "cannot size string type");
  const H5T_str_t pad = H5Tget_strpad(type.get());
  where.check(H5Tset_strpad(mem.get(), pad == H5T_STR_SPACEPAD ? pad : H5T_STR_NULLPAD), path,
              "cannot set string padding");
  where.check(H5Tset_cset(mem.get(), cset), path, "cannot set charset");
  std::string out(size, '\0');
  where.check(H5Aread(attr.get(), mem.get(), out.data()), path, "cannot read " + what);
  out.resize(std::strlen(out.c_str()));
  if (pad == H5T_STR_SPACEPAD) out.erase(out.find_last_not_of(' ') + 1);
  return out;
}

std::vector<std::string> H5Reader::list(const std::string& raw_path) const {
  QuietErrors quiet;
  const Where& where = impl_->where;
  const std::string path = normalize(raw_path);
  if (!impl_->exists(path)) where.fail(path, "no such group");
  const GroupHandle group(
      where.check(H5Gopen2(impl_->file.get(), path.c_str(), H5P_DEFAULT), path, "not a group"));
  // One pass in the storage's own order, then sorted here. By index (H5Lget_name_by_idx)
  // libhdf5 1.10 builds and frees a table of the group's links for every name, which costs
  // n^2 and is where it crashes on some malformed groups (H5G__link_release_table).
  struct Listing {
    std::vector<std::string> names;
    bool failed = false;
  } listing;
  const auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) noexcept {
    auto* out = static_cast<Listing*>(data);
    try {  // no exception may cross the C library
      out->names.emplace_back(name);
      return herr_t{0};
    } catch (...) {
      out->failed = true;
      return herr_t{-1};
    }
  };
  hsize_t index = 0;
  const herr_t status =
      H5Literate(group.get(), H5_INDEX_NAME, H5_ITER_NATIVE, &index, collect, &listing);
  if (listing.failed) where.fail(path, "cannot list the members: out of memory");
  if (status < 0) where.fail_h5(path, "cannot list the members");
  std::vector<std::string> names = std::move(listing.names);
  std::sort(names.begin(), names.end());
  return names;
}

std::string H5Reader::object_id(const std::string& raw_path) const {
  QuietErrors quiet;
  const Where& where = impl_->where;
  const std::string path = normalize(raw_path);
  if (!impl_->exists(path)) where.fail(path, "no such object");
#if H5_VERSION_GE(1, 12, 0)
  H5O_info2_t info{};
  where.check(
      H5Oget_info_by_name3(impl_->file.get(), path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
      path, "cannot get object info");
  return std::to_string(info.fileno) + ":" +
         std::string(reinterpret_cast<const char*>(&info.token), sizeof info.token);
#else
  H5O_info_t info{};
  where.check(
      H5Oget_info_by_name2(impl_->file.get(), path.c_str(), &info, H5O_INFO_BASIC, H5P_DEFAULT),
      path, "cannot get object info");
  return std::to_string(info.fileno) + ":" + std::to_string(info.addr);
#endif
}

std::vector<std::string> H5Reader::attr_names(const std::string& raw_path) const {
  QuietErrors quiet;
  const Where& where = impl_->where;
  const std::string path = normalize(raw_path);
  const hid_t obj = impl_->object(path, "no such object");
  const int count = where.check(H5Aget_num_attrs(obj), path, "cannot count attributes");
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) {
    const auto idx = static_cast<hsize_t>(i);
    const ssize_t len = where.check(
        H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, idx, nullptr, 0, H5P_DEFAULT),
        path, "cannot get attribute name");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    where.check(H5Aget_name_by_idx(obj, ".", H5_INDEX_NAME, H5_ITER_INC, idx, name.data(),
                                   name.size(), H5P_DEFAULT),
                path, "cannot get attribute name");
    name.resize(static_cast<std::size_t>(len));
    names.push_back(std::move(name));
  }
  std::sort(names.begin(), names.end());
  return names;
}

void h5_close_library() {
  (void)H5close();
}

}  // namespace skyrelay::cosim
