#include "sweep_journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "sweep_files.hpp"

namespace skyrelay::cosim::detail {
namespace {

constexpr const char* kMagic = "skyrelay-sweep-journal";
constexpr int kVersion = 1;
// Far above any sweep within kMaxInstances (a record is ~200 bytes without extras).
constexpr std::uintmax_t kMaxJournalBytes = std::uintmax_t{16} << 30;

void put_double(std::string& out, double v) {
  char buf[64];
  // Shortest text that reads back to the same double: results stay bit-exact.
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
  out.push_back(' ');
}

template <typename Int>
void put_int(std::string& out, Int v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
  out.push_back(' ');
}

/// Percent-encodes whitespace, '%' and control bytes, so the reason is one field.
std::string encode_text(const std::string& s) {
  std::string out = "r:";
  for (const unsigned char c : s) {
    if (c <= 0x20 || c == '%' || c == 0x7f) {
      static const char* hex = "0123456789ABCDEF";
      out.push_back('%');
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  return out;
}

bool decode_text(std::string_view field, std::string& out) {
  if (field.substr(0, 2) != "r:") return false;
  out.clear();
  for (std::size_t i = 2; i < field.size(); ++i) {
    if (field[i] != '%') {
      out.push_back(field[i]);
      continue;
    }
    if (i + 2 >= field.size()) return false;
    unsigned v = 0;
    const auto res = std::from_chars(field.data() + i + 1, field.data() + i + 3, v, 16);
    if (res.ec != std::errc() || res.ptr != field.data() + i + 3) return false;
    out.push_back(static_cast<char>(v));
    i += 2;
  }
  return true;
}

/// Reads space-separated fields of a record.
class Fields {
 public:
  explicit Fields(std::string_view s) : s_(s) {}
  std::string_view next() {
    const std::size_t end = std::min(s_.find(' ', pos_), s_.size());
    const std::string_view f = s_.substr(pos_, end - pos_);
    pos_ = end + 1;
    ok_ = ok_ && !f.empty();
    return f;
  }
  template <typename T>
  T number() {
    const std::string_view f = next();
    T v{};
    const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
    if (res.ec != std::errc() || res.ptr != f.data() + f.size()) ok_ = false;
    return v;
  }
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ >= s_.size(); }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

std::string header_line(const std::string& hash, const std::string& name) {
  std::string n = name;
  for (char& c : n) {
    if (c == ' ' || c == '\n') c = '_';
  }
  return std::string(kMagic) + " " + std::to_string(kVersion) + " " + hash + " " + n + "\n";
}

}  // namespace

std::uint64_t fnv1a64(std::string_view text, std::uint64_t h) {
  for (const unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string encode_record(const InstanceResult& r) {
  std::string out;
  out.reserve(160 + 24 * (r.gn_bits.size() + r.gn_position_m.size() + r.trajectory_m.size()));
  put_int(out, r.grid_index);
  put_int(out, r.mc_index);
  put_int(out, r.seed);
  put_int(out, static_cast<std::int32_t>(r.status));
  put_double(out, r.r_min_bits);
  put_int(out, r.slots);
  put_double(out, r.energy_j);
  put_double(out, r.wall_time_s);
  put_double(out, r.flown_r_min_bits);
  put_double(out, r.flown_energy_j);
  put_int(out, r.gn_bits.size());
  for (const double v : r.gn_bits) put_double(out, v);
  put_int(out, r.gn_position_m.size());
  for (const double v : r.gn_position_m) put_double(out, v);
  put_int(out, r.served_gn.size());
  for (const double v : r.trajectory_m) put_double(out, v);
  for (const std::int32_t v : r.served_gn) put_int(out, v);
  out += encode_text(r.reason);
  char sum[24];
  const auto res = std::to_chars(sum, sum + sizeof sum, fnv1a64(out), 16);
  out += " *";
  out.append(sum, res.ptr);
  out.push_back('\n');
  return out;
}

bool decode_record(const std::string& line, InstanceResult& r) {
  const std::size_t star = line.rfind(" *");
  if (star == std::string::npos) return false;
  const std::string_view body(line.data(), star);
  std::uint64_t sum = 0;
  const char* first = line.data() + star + 2;
  const char* last = line.data() + line.size();
  const auto res = std::from_chars(first, last, sum, 16);
  if (res.ec != std::errc() || res.ptr != last || sum != fnv1a64(body)) return false;

  Fields f(body);
  r = InstanceResult{};
  r.grid_index = f.number<std::int32_t>();
  r.mc_index = f.number<std::int32_t>();
  r.seed = f.number<std::uint64_t>();
  r.status = static_cast<InstanceStatus>(f.number<std::int32_t>());
  r.r_min_bits = f.number<double>();
  r.slots = f.number<std::int32_t>();
  r.energy_j = f.number<double>();
  r.wall_time_s = f.number<double>();
  r.flown_r_min_bits = f.number<double>();
  r.flown_energy_j = f.number<double>();
  const auto read_doubles = [&f](std::vector<double>& v, std::size_t n) {
    v.resize(n);
    for (double& x : v) x = f.number<double>();
  };
  const auto n_bits = f.number<std::size_t>();
  if (!f.ok() || n_bits > 1u << 20) return false;
  read_doubles(r.gn_bits, n_bits);
  const auto n_layout = f.number<std::size_t>();
  if (!f.ok() || n_layout > 1u << 20) return false;
  read_doubles(r.gn_position_m, n_layout);
  const auto n_traj = f.number<std::size_t>();
  if (!f.ok() || n_traj > 1u << 24) return false;
  read_doubles(r.trajectory_m, 3 * n_traj);
  r.served_gn.resize(n_traj);
  for (std::int32_t& x : r.served_gn) x = f.number<std::int32_t>();
  if (!f.ok()) return false;
  if (!decode_text(f.next(), r.reason)) return false;
  return f.ok() && f.at_end();
}

namespace {

/// Parses a journal's text: checks the header and appends the complete records. Returns
/// the byte count of the valid prefix (header and complete lines).
std::size_t parse_journal(const std::string& path, const std::string& text, const std::string& hash,
                          std::vector<InstanceResult>& records) {
  const std::size_t nl = text.find('\n');
  const std::string first = text.substr(0, nl == std::string::npos ? text.size() : nl + 1);
  std::istringstream hs(first);
  std::string magic, their_hash;
  int version = 0;
  hs >> magic >> version >> their_hash;
  if (magic != kMagic || nl == std::string::npos) {
    throw SweepError(path + ": not a skyrelay sweep journal; remove it or choose another --out");
  }
  if (version != kVersion || their_hash != hash) {
    throw SweepError(path + ": journal of a different sweep (hash " + their_hash + ", this sweep " +
                     hash +
                     "): the sweep file, its base scenario, --set or --fly changed; "
                     "remove the journal or choose another --out");
  }
  std::size_t keep = nl + 1;
  std::size_t pos = nl + 1;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // torn last line: dropped
    InstanceResult r;
    if (decode_record(text.substr(pos, end - pos), r)) records.push_back(std::move(r));
    pos = end + 1;
    keep = pos;
  }
  return keep;
}

}  // namespace

bool read_journal(const std::filesystem::path& file, const std::string& hash,
                  std::vector<InstanceResult>& records) {
  const auto text = read_text_nofollow(file, kMaxJournalBytes);
  if (!text) return false;
  if (!text->empty()) (void)parse_journal(file.string(), *text, hash, records);
  return true;
}

Journal::Journal(const std::filesystem::path& file, const std::string& hash,
                 const std::string& name, std::vector<InstanceResult>& records)
    : file_(file) {
  const std::string path = file.string();
  // An advisory lock on a side file: two sweep processes on one journal would interleave
  // records and race on sweep.h5.
  const std::string lock_path = path + ".lock";
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw SweepError(lock_path + ": cannot create lock file: " + std::strerror(errno));
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw SweepError(path + ": another sweep process is using this journal");
  }

  const std::string header = header_line(hash, name);
  std::size_t keep = 0;  // bytes of the valid prefix
  bool fresh = true;
  try {
    const auto text = read_text_nofollow(file, kMaxJournalBytes);
    if (text && !text->empty()) {
      keep = parse_journal(path, *text, hash, records);
      fresh = false;
    }
  } catch (...) {
    ::close(lock_fd_);
    throw;
  }
  // O_NOFOLLOW: a planted link in the output folder is refused, never written through.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0 || ::ftruncate(fd, static_cast<off_t>(fresh ? 0 : keep)) != 0 ||
      ::lseek(fd, 0, SEEK_END) < 0) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    ::close(lock_fd_);
    throw SweepError(path + ": cannot open journal: " + std::strerror(err));
  }
  out_ = ::fdopen(fd, "wb");
  if (out_ == nullptr) {
    ::close(fd);
    ::close(lock_fd_);
    throw SweepError(path + ": cannot open journal: " + std::strerror(errno));
  }
  if (fresh) {
    std::fwrite(header.data(), 1, header.size(), out_);
    std::fflush(out_);
  }
}

Journal::~Journal() {
  if (out_ != nullptr) std::fclose(out_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

void Journal::append(const InstanceResult& r) {
  const std::string line = encode_record(r);
  if (std::fwrite(line.data(), 1, line.size(), out_) != line.size() || std::fflush(out_) != 0) {
    throw SweepError(file_.string() + ": cannot append to journal: " + std::strerror(errno));
  }
}

}  // namespace skyrelay::cosim::detail
