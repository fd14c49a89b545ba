#include "sweep_journal.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "sweep_files.hpp"

namespace skyrelay::cosim::detail {
namespace {

constexpr const char* kMagic = "skyrelay-sweep-journal";
constexpr int kVersion = 2;  // 2: CRC-32C records; 1 (FNV-1a) is still read
// Far above any sweep within kMaxInstances (a record is ~200 bytes without extras).
constexpr std::uintmax_t kMaxJournalBytes = std::uintmax_t{16} << 30;
constexpr std::size_t kMaxReportedBadLines = 20;
constexpr std::size_t kMaxGroundNodes = 10'000;  // ground_nodes.count's bound
constexpr std::size_t kMaxWaypoints = 100'000;   // scenarios::WorkLimits::kMaxSlots
constexpr double kMaxAbsValue = 1e18;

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
    if (pos_ > s_.size()) {  // past the last field: a short (forged) record
      ok_ = false;
      return {};
    }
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

std::uint32_t crc32c(std::string_view text) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (const unsigned char b : text) c = table[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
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
  char sum[16];
  std::snprintf(sum, sizeof sum, " #%08x", static_cast<unsigned>(crc32c(out)));
  out += sum;
  out.push_back('\n');
  return out;
}

bool decode_record(const std::string& line, InstanceResult& r) {
  // " #" + 8 hex digits (CRC-32C), or a version 1 record's " *" + FNV-1a 64.
  const std::size_t mark = line.rfind(' ');
  if (mark == std::string::npos || mark + 2 >= line.size()) return false;
  const std::string_view body(line.data(), mark);
  const char kind = line[mark + 1];
  const char* first = line.data() + mark + 2;
  const char* last = line.data() + line.size();
  std::uint64_t sum = 0;
  const auto res = std::from_chars(first, last, sum, 16);
  if (res.ec != std::errc() || res.ptr != last) return false;
  if (kind == '#') {
    if (last - first != 8 || sum != crc32c(body)) return false;
  } else if (kind != '*' || sum != fnv1a64(body)) {
    return false;
  }

  Fields f(body);
  r = InstanceResult{};
  r.grid_index = f.number<std::int32_t>();
  r.mc_index = f.number<std::int32_t>();
  r.seed = f.number<std::uint64_t>();
  const auto status = f.number<std::int32_t>();
  if (status < 0 || status > static_cast<std::int32_t>(InstanceStatus::failed)) return false;
  r.status = static_cast<InstanceStatus>(status);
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
  // At most the scenario schema's 10^4 GNs and WorkLimits::kMaxSlots waypoints: a forged
  // count cannot make the aggregation allocate I x K beyond what a real sweep could.
  if (!f.ok() || n_bits > kMaxGroundNodes) return false;
  read_doubles(r.gn_bits, n_bits);
  const auto n_layout = f.number<std::size_t>();
  // (x, y) pairs: an odd count would make the aggregation copy past its rows.
  if (!f.ok() || n_layout > 2 * kMaxGroundNodes || n_layout % 2 != 0) return false;
  read_doubles(r.gn_position_m, n_layout);
  const auto n_traj = f.number<std::size_t>();
  if (!f.ok() || n_traj > kMaxWaypoints) return false;
  read_doubles(r.trajectory_m, 3 * n_traj);
  r.served_gn.resize(n_traj);
  for (std::int32_t& x : r.served_gn) x = f.number<std::int32_t>();
  if (!f.ok()) return false;
  if (!decode_text(f.next(), r.reason)) return false;
  if (!f.ok() || !f.at_end()) return false;
  // Values no instance produces: a non-finite planned result or waypoint, a negative slot
  // count or wall time, anything beyond +-1e18 (bits, joules, metres, seconds: far past any
  // run, and small enough that the statistics' squares stay finite). NaN is a missing
  // value only where one may be missing (the flown results without --fly, a GN's bits).
  const auto bounded = [](double v) { return std::abs(v) <= kMaxAbsValue; };
  const auto bounded_or_missing = [](double v) {
    return std::isnan(v) || std::abs(v) <= kMaxAbsValue;
  };
  return bounded(r.r_min_bits) && bounded(r.energy_j) && bounded(r.wall_time_s) &&
         r.wall_time_s >= 0.0 && r.slots >= 0 && bounded_or_missing(r.flown_r_min_bits) &&
         bounded_or_missing(r.flown_energy_j) &&
         std::all_of(r.gn_bits.begin(), r.gn_bits.end(), bounded_or_missing) &&
         std::all_of(r.trajectory_m.begin(), r.trajectory_m.end(), bounded) &&
         std::all_of(r.gn_position_m.begin(), r.gn_position_m.end(), bounded);
}

namespace {

/// Parses a journal's text: checks the header and appends the complete records. Returns
/// the byte count of the valid prefix (header and complete lines).
std::size_t parse_journal(const std::string& path, const std::string& text, const std::string& hash,
                          std::vector<InstanceResult>& records, std::vector<std::string>* skipped) {
  const std::size_t nl = text.find('\n');
  const std::string first = text.substr(0, nl == std::string::npos ? text.size() : nl + 1);
  std::istringstream hs(first);
  std::string magic, their_hash;
  int version = 0;
  hs >> magic >> version >> their_hash;
  if (magic != kMagic || nl == std::string::npos) {
    throw SweepError(path + ": not a skyrelay sweep journal; remove it or choose another --out");
  }
  if ((version != kVersion && version != 1) || their_hash != hash) {
    throw SweepError(path + ": journal of a different sweep (hash " + their_hash + ", this sweep " +
                     hash +
                     "): the sweep file, its base scenario, --set or --fly changed; "
                     "remove the journal or choose another --out");
  }
  std::size_t keep = nl + 1;
  std::size_t pos = nl + 1;
  std::size_t line = 1, bad = 0;
  while (pos < text.size()) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;  // torn last line: dropped
    ++line;
    InstanceResult r;
    if (decode_record(text.substr(pos, end - pos), r)) {
      records.push_back(std::move(r));
    } else if (skipped != nullptr && ++bad <= kMaxReportedBadLines) {
      skipped->push_back(path + ":" + std::to_string(line) +
                         ": not a valid journal record (checksum or fields); skipped");
    }
    pos = end + 1;
    keep = pos;
  }
  if (skipped != nullptr && bad > kMaxReportedBadLines) {
    skipped->push_back(path + ": " + std::to_string(bad - kMaxReportedBadLines) +
                       " more invalid records skipped");
  }
  return keep;
}

}  // namespace

bool read_journal(const std::filesystem::path& file, const std::string& hash,
                  std::vector<InstanceResult>& records, std::vector<std::string>* skipped) {
  const auto text = read_text_nofollow(file, kMaxJournalBytes);
  if (!text) return false;
  if (!text->empty()) (void)parse_journal(file.string(), *text, hash, records, skipped);
  return true;
}

Journal::Journal(const std::filesystem::path& file, const std::string& hash,
                 const std::string& name, std::vector<InstanceResult>& records,
                 std::vector<std::string>* skipped)
    : file_(file) {
  const std::string path = file.string();
  // An advisory lock on a side file: two sweep processes on one journal would interleave
  // records and race on sweep.h5.
  const std::string lock_path = path + ".lock";
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw SweepError(lock_path + ": cannot create lock file: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(lock_fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw SweepError(lock_path + ": not a regular file; remove it");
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
      keep = parse_journal(path, *text, hash, records, skipped);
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
