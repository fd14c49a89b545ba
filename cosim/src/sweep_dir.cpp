// A sweep folder: shards, the frozen spec, every journal read together, merge, status.

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <tuple>

#include "skyrelay/cosim/h5.hpp"
#include "skyrelay/cosim/sweep.hpp"
#include "skyrelay/cosim/sweep_slurm.hpp"
#include "sweep_files.hpp"
#include "sweep_journal.hpp"

namespace skyrelay::cosim {
namespace fs = std::filesystem;

// =======================================================================================
// Files written atomically, read without following links.

namespace detail {

void write_text_atomic(const fs::path& file, const std::string& text) {
  // Unique per process and call; O_EXCL so an existing (planted) name is never reused.
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  const std::string tmp = file.string() + ".tmp." + std::to_string(::getpid()) + "." +
                          std::to_string(counter.fetch_add(1)) + "." + std::to_string(rd());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) throw SweepError(file.string() + ": cannot create: " + std::strerror(errno));
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw SweepError(file.string() + ": cannot write: " + std::strerror(err));
    }
    off += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), file.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw SweepError(file.string() + ": cannot write: " + std::strerror(err));
  }
}

std::optional<std::string> read_text_nofollow(const fs::path& file, std::uintmax_t max_bytes) {
  // O_NONBLOCK: opening a FIFO planted in the folder must not wait for a writer; it is
  // then refused as not a regular file (reads of a regular file ignore the flag).
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENOENT) return std::nullopt;
    throw SweepError(file.string() + ": cannot read: " + std::strerror(errno) +
                     (errno == ELOOP ? " (a symbolic link; skyrelay never follows one)" : ""));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) ||
      static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw SweepError(file.string() + ": not a regular file of at most " +
                     (max_bytes >= (1u << 20) ? std::to_string(max_bytes >> 20) + " MiB"
                                              : std::to_string(max_bytes >> 10) + " KiB"));
  }
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw SweepError(file.string() + ": cannot read: " + std::strerror(err));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string encode_progress(const ProgressRecord& p) {
  std::ostringstream o;
  o.precision(17);
  o << "skyrelay-sweep-progress 1\n"
    << "shard " << to_string(p.shard) << "\n"
    << "started_unix_s " << p.started_unix_s << "\n"
    << "updated_unix_s " << p.updated_unix_s << "\n"
    << "done " << p.done << "\ntotal " << p.total << "\nresumed " << p.resumed << "\nrun " << p.run
    << "\njobs " << p.jobs << "\nfinished " << (p.finished ? 1 : 0) << "\nhost "
    << (p.host.empty() ? "?" : p.host) << "\npid " << p.pid << "\n";
  return o.str();
}

std::optional<ProgressRecord> decode_progress(const std::string& text, std::string* error) {
  // Strict: the magic line, then one "key value" per line, each key once, every value
  // parsed whole. The first problem is described as "LINE: ...".
  const auto fail = [&](std::size_t line, const std::string& why) -> std::optional<ProgressRecord> {
    if (error != nullptr) *error = std::to_string(line) + ": " + why;
    return std::nullopt;
  };
  ProgressRecord p;
  std::size_t pos = 0, line = 0;
  std::vector<std::string> seen;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) return fail(line + 1, "no newline at the end (a torn file)");
    const std::string_view l(text.data() + pos, nl - pos);
    pos = nl + 1;
    ++line;
    if (line == 1) {
      if (l != "skyrelay-sweep-progress 1")
        return fail(
            1, "expected 'skyrelay-sweep-progress 1', got '" + std::string(l.substr(0, 60)) + "'");
      continue;
    }
    const std::size_t sp = l.find(' ');
    if (sp == std::string_view::npos || sp == 0 || sp + 1 >= l.size())
      return fail(line, "expected 'key value'");
    const std::string key(l.substr(0, sp));
    const std::string_view v = l.substr(sp + 1);
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      return fail(line, "key '" + key + "' given twice");
    seen.push_back(key);
    const auto num = [&](auto& out) {
      const auto res = std::from_chars(v.data(), v.data() + v.size(), out);
      return res.ec == std::errc() && res.ptr == v.data() + v.size();
    };
    bool ok = true;
    if (key == "shard") {
      try {
        p.shard = parse_shard(std::string(v));
      } catch (const SweepError&) {
        ok = false;
      }
    } else if (key == "started_unix_s") {
      ok = num(p.started_unix_s) && std::isfinite(p.started_unix_s);
    } else if (key == "updated_unix_s") {
      ok = num(p.updated_unix_s) && std::isfinite(p.updated_unix_s);
    } else if (key == "done") {
      ok = num(p.done);
    } else if (key == "total") {
      ok = num(p.total);
    } else if (key == "resumed") {
      ok = num(p.resumed);
    } else if (key == "run") {
      ok = num(p.run);
    } else if (key == "jobs") {
      ok = num(p.jobs) && p.jobs >= 0;
    } else if (key == "finished") {
      ok = v == "0" || v == "1";
      p.finished = v == "1";
    } else if (key == "host") {
      p.host = std::string(v);
      ok = v.find(' ') == std::string_view::npos;
    } else if (key == "pid") {
      ok = num(p.pid) && p.pid >= 0;
    } else {
      return fail(line, "unknown key '" + key.substr(0, 40) + "'");
    }
    if (!ok) return fail(line, key + ": invalid value '" + std::string(v.substr(0, 60)) + "'");
  }
  if (line == 0) return fail(1, "empty");
  for (const char* k : {"shard", "updated_unix_s", "started_unix_s", "finished", "pid", "host"}) {
    if (std::find(seen.begin(), seen.end(), k) == seen.end())
      return fail(line, std::string("key '") + k + "' missing");
  }
  if (p.done > p.total || p.run > p.done)
    return fail(line, "done, run and total inconsistent (run <= done <= total)");
  return p;
}

bool process_gone_on_this_host(const std::string& host, long pid) {
  char here[256] = "";
  if (::gethostname(here, sizeof here - 1) != 0 || host != here || pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace detail

// =======================================================================================
// Shards.

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  const auto num = [&](std::string_view t, int& v) {
    const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
    return res.ec == std::errc() && res.ptr == t.data() + t.size() && !t.empty();
  };
  if (slash == std::string::npos || !num(std::string_view(text).substr(0, slash), s.index) ||
      !num(std::string_view(text).substr(slash + 1), s.count) || s.count < 1 ||
      s.count > static_cast<int>(kMaxShards) || s.index < 0 || s.index >= s.count) {
    throw SweepError("--shard: expected I/N with 0 <= I < N <= " + std::to_string(kMaxShards) +
                     " (e.g. 0/4; Slurm's array task id), got '" + text + "'");
  }
  return s;
}

std::string to_string(const Shard& s) {
  return std::to_string(s.index) + "/" + std::to_string(s.count);
}

std::vector<std::size_t> run_order(const SweepSpec& spec) {
  const std::size_t G = spec.grid_points();
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  std::vector<std::size_t> order;
  order.reserve(G * M);
  for (std::size_t m = 0; m < M; ++m)
    for (std::size_t g = 0; g < G; ++g) order.push_back(g * M + m);
  return order;
}

std::vector<std::size_t> shard_instances(const SweepSpec& spec, const Shard& shard) {
  const std::vector<std::size_t> order = run_order(spec);
  if (shard.whole()) return order;
  std::vector<std::size_t> out;
  out.reserve(order.size() / static_cast<std::size_t>(shard.count) + 1);
  for (std::size_t j = static_cast<std::size_t>(shard.index); j < order.size();
       j += static_cast<std::size_t>(shard.count)) {
    out.push_back(order[j]);
  }
  return out;
}

int shard_of(const SweepSpec& spec, std::size_t instance, int count) {
  // Instance g * M + m stands at position m * G + g of the run order.
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  const std::size_t j = (instance % M) * spec.grid_points() + instance / M;
  return static_cast<int>(j % static_cast<std::size_t>(count));
}

fs::path SweepDir::journal(const Shard& s) const {
  if (s.whole()) return root / "journal.txt";
  return root / "shards" /
         ("journal-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".txt");
}

fs::path SweepDir::progress(const Shard& s) const {
  if (s.whole()) return root / "progress.txt";
  return root / "shards" /
         ("progress-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".txt");
}

// =======================================================================================
// The frozen spec.

namespace {

constexpr const char* kSpecFormat = "skyrelay-sweep-spec 1";

std::string spec_text(const SweepSpec& spec) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << kSpecFormat;
  e << YAML::Key << "hash" << YAML::Value << spec.hash();
  e << YAML::Key << "name" << YAML::Value << YAML::DoubleQuoted << spec.name;
  e << YAML::Key << "source" << YAML::Value << YAML::DoubleQuoted << spec.source;
  e << YAML::Key << "monte_carlo" << YAML::Value << spec.monte_carlo;
  e << YAML::Key << "fly" << YAML::Value << spec.fly;
  e << YAML::Key << "sets" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : spec.set_overrides()) e << YAML::DoubleQuoted << s;
  e << YAML::EndSeq;
  e << YAML::Key << "text" << YAML::Value << YAML::DoubleQuoted << spec.text;
  e << YAML::Key << "base_yaml" << YAML::Value << YAML::DoubleQuoted << spec.base_yaml;
  e << YAML::EndMap;
  return "# The sweep this folder holds, as run: read by `skyrelay sweep merge` and `status`.\n" +
         std::string(e.c_str()) + "\n";
}

YAML::Node load_spec_node(const fs::path& file, const std::string& text) {
  YAML::Node n;
  try {
    n = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SweepError(file.string() + ": not a sweep spec: " + e.what());
  }
  if (!n.IsMap() || !n["format"] || n["format"].as<std::string>("") != kSpecFormat) {
    throw SweepError(file.string() + ": not a skyrelay sweep spec (" + kSpecFormat + ")");
  }
  return n;
}

}  // namespace

void write_sweep_dir_spec(const SweepSpec& spec, const fs::path& dir) {
  const SweepDir d{dir};
  const std::string text = spec_text(spec);
  if (const auto old = detail::read_text_nofollow(d.spec())) {
    if (*old == text) return;
    const YAML::Node n = load_spec_node(d.spec(), *old);
    const std::string their = n["hash"].as<std::string>("");
    if (their != spec.hash()) {
      throw SweepError(
          dir.string() + ": holds another sweep (" + n["name"].as<std::string>("?") + ", hash " +
          their + "; this is " + spec.name + ", hash " + spec.hash() +
          "): the sweep file, its base scenario, --set or --fly changed; choose another --out");
    }
  }
  detail::write_text_atomic(d.spec(), text);
}

SweepSpec load_sweep_dir_spec(const fs::path& dir) {
  const SweepDir d{dir};
  const auto text = detail::read_text_nofollow(d.spec());
  if (!text) {
    throw SweepError(d.spec().string() +
                     ": missing: not a sweep folder (run `skyrelay sweep FILE --out " +
                     dir.string() + "` first)");
  }
  const YAML::Node n = load_spec_node(d.spec(), *text);
  SweepSpec spec;
  try {
    std::vector<std::string> sets;
    for (const auto& s : n["sets"]) sets.push_back(s.as<std::string>());
    spec = detail::parse_sweep_with_base(n["text"].as<std::string>(), n["source"].as<std::string>(),
                                         sets, n["base_yaml"].as<std::string>());
    set_monte_carlo(spec, n["monte_carlo"].as<long>());
    spec.fly = n["fly"].as<bool>();
  } catch (const YAML::Exception& e) {
    throw SweepError(d.spec().string() + ": incomplete sweep spec: " + e.what());
  } catch (const SweepError& e) {
    throw SweepError(d.spec().string() + ": the frozen sweep no longer loads: " + e.what());
  }
  if (spec.hash() != n["hash"].as<std::string>("")) {
    throw SweepError(d.spec().string() + ": the frozen sweep has hash " + spec.hash() +
                     " under this skyrelay, not " + n["hash"].as<std::string>("") +
                     " as recorded (written by another version?)");
  }
  return spec;
}

// =======================================================================================
// Every journal of a folder.

namespace {

struct JournalFile {
  fs::path path;
  Shard shard;
};

std::vector<JournalFile> journal_files(const fs::path& dir) {
  const SweepDir d{dir};
  std::vector<JournalFile> out;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(d.journal({}), ec))) out.push_back({d.journal({}), {}});
  const fs::path shards = dir / "shards";
  const fs::file_status st = fs::symlink_status(shards, ec);
  if (!fs::exists(st)) return out;
  if (fs::is_symlink(st)) {
    throw SweepError(shards.string() +
                     ": a symbolic link; skyrelay never follows one (replace it by the folder)");
  }
  if (!fs::is_directory(st)) throw SweepError(shards.string() + ": not a folder");
  std::vector<JournalFile> found;
  fs::directory_iterator it(shards, ec);
  if (ec) throw SweepError(shards.string() + ": cannot list: " + ec.message());
  for (const auto& e : it) {
    // journal-I-of-N.txt
    std::string name = e.path().filename().string();
    static const std::string kPrefix = "journal-", kSuffix = ".txt";
    if (name.size() <= kPrefix.size() + kSuffix.size() || name.rfind(kPrefix, 0) != 0 ||
        name.compare(name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
      continue;
    }
    name = name.substr(kPrefix.size(), name.size() - kPrefix.size() - kSuffix.size());
    const auto of = name.find("-of-");
    if (of == std::string::npos) continue;
    try {
      found.push_back({e.path(), parse_shard(name.substr(0, of) + "/" + name.substr(of + 4))});
    } catch (const SweepError&) {
      continue;  // not one of ours
    }
  }
  std::sort(found.begin(), found.end(), [](const JournalFile& a, const JournalFile& b) {
    return std::tie(a.shard.count, a.shard.index) < std::tie(b.shard.count, b.shard.index);
  });
  out.insert(out.end(), found.begin(), found.end());
  return out;
}

void add_records(const SweepSpec& spec, std::vector<InstanceResult>& records, Collected& c) {
  const std::size_t G = spec.grid_points();
  const auto M = static_cast<std::size_t>(spec.monte_carlo);
  for (auto& r : records) {
    // Records beyond this run's grid or Monte Carlo count (an earlier, larger --mc) are
    // kept in their journal but not used.
    if (r.grid_index < 0 || static_cast<std::size_t>(r.grid_index) >= G || r.mc_index < 0 ||
        static_cast<std::size_t>(r.mc_index) >= M) {
      continue;
    }
    const std::size_t i =
        static_cast<std::size_t>(r.grid_index) * M + static_cast<std::size_t>(r.mc_index);
    if (c.done[i] || r.seed != instance_seed(spec, r.mc_index)) continue;
    c.results[i] = std::move(r);
    c.done[i] = 1;
    ++c.n_done;
  }
  records.clear();
}

}  // namespace

Collected collect_journals(const SweepSpec& spec, const fs::path& dir) {
  Collected c;
  c.results.resize(spec.instances());
  c.done.assign(spec.instances(), 0);
  for (const JournalFile& j : journal_files(dir)) {
    std::vector<InstanceResult> records;
    if (detail::read_journal(j.path, spec.hash(), records, &c.skipped)) ++c.journals;
    add_records(spec, records, c);
  }
  return c;
}

namespace detail {
/// As collect_journals, skipping `own` (the caller's journal, already read).
void collect_other_journals(const SweepSpec& spec, const fs::path& dir, const fs::path& own,
                            std::vector<InstanceResult>& own_records, Collected& c) {
  c.results.resize(spec.instances());
  c.done.assign(spec.instances(), 0);
  add_records(spec, own_records, c);
  ++c.journals;
  for (const JournalFile& j : journal_files(dir)) {
    if (j.path == own) continue;
    std::vector<InstanceResult> records;
    if (read_journal(j.path, spec.hash(), records, &c.skipped)) ++c.journals;
    add_records(spec, records, c);
  }
}
}  // namespace detail

// =======================================================================================
// Merge.

MergeOutcome merge_sweep(const fs::path& dir) {
  return merge_sweep(load_sweep_dir_spec(dir), dir);
}

MergeOutcome merge_sweep(const SweepSpec& spec, const fs::path& dir) {
  Collected c = collect_journals(spec, dir);
  MergeOutcome out;
  out.total = spec.instances();
  out.done = c.n_done;
  out.journals = c.journals;
  for (std::size_t i = 0; i < c.done.size(); ++i) {
    if (!c.done[i]) out.missing.push_back(i);
  }
  out.complete = out.missing.empty();
  out.skipped = std::move(c.skipped);
  out.h5_path = SweepDir{dir}.h5();
  write_sweep_h5(out.h5_path, spec, c.results, c.done);  // refuses to lose instances
  return out;
}

std::string describe_missing(const SweepSpec& spec, const std::vector<std::size_t>& missing,
                             int shard_count, std::size_t max_items) {
  std::string out = detail::ranges_text(missing, ", ", max_items);
  if (shard_count > 1) {
    std::vector<std::size_t> per_shard(static_cast<std::size_t>(shard_count), 0);
    for (const std::size_t i : missing) ++per_shard[shard_of(spec, i, shard_count)];
    std::string per;
    for (int s = 0; s < shard_count; ++s) {
      const std::size_t n = per_shard[static_cast<std::size_t>(s)];
      if (n > 0) {
        if (!per.empty()) per += ", ";
        per += "shard " + std::to_string(s) + "/" + std::to_string(shard_count) + ": " +
               std::to_string(n);
      }
    }
    if (!per.empty()) out += " (" + per + ")";
  }
  return out;
}

// =======================================================================================
// Status.

int sweep_shard_layout(const fs::path& dir) {
  int n = last_slurm_task_count(dir);
  if (n > 0) return n;
  fs::file_time_type newest{};
  for (const JournalFile& j : journal_files(dir)) {
    std::error_code ec;
    const auto t = fs::last_write_time(j.path, ec);
    if (!ec && (n <= 0 || t > newest)) {
      newest = t;
      n = j.shard.count;
    }
  }
  return std::max(1, n);
}

SweepStatus sweep_status(const fs::path& dir, int shard_count) {
  const SweepSpec spec = load_sweep_dir_spec(dir);
  const Collected c = collect_journals(spec, dir);
  const SweepDir d{dir};
  SweepStatus st;
  st.name = spec.name;
  st.hash = spec.hash();
  st.total = spec.instances();
  st.done = c.n_done;
  double wall_sum = 0.0;
  for (std::size_t i = 0; i < c.done.size(); ++i) {
    if (!c.done[i]) continue;
    wall_sum += c.results[i].wall_time_s;
    st.failed += c.results[i].status != InstanceStatus::ok;
  }
  if (st.done > 0) st.mean_instance_s = wall_sum / static_cast<double>(st.done);
  if (std::isfinite(st.mean_instance_s))
    st.remaining_core_s = static_cast<double>(st.total - st.done) * st.mean_instance_s;

  // The layout to show: asked for, else the folder's latest.
  const int n = shard_count > 0 ? shard_count : sweep_shard_layout(dir);
  st.shard_count = std::max(1, n);
  const double now = detail::unix_now_s();
  std::vector<std::size_t> totals(static_cast<std::size_t>(st.shard_count), 0), dones = totals;
  for (std::size_t i = 0; i < c.done.size(); ++i) {
    const auto s = static_cast<std::size_t>(shard_of(spec, i, st.shard_count));
    ++totals[s];
    dones[s] += c.done[i] != 0;
  }
  for (int s = 0; s < st.shard_count; ++s) {
    ShardStatus sh;
    sh.shard = {s, st.shard_count};
    sh.total = totals[static_cast<std::size_t>(s)];
    sh.done = dones[static_cast<std::size_t>(s)];
    std::error_code ec;
    sh.started = fs::exists(fs::symlink_status(d.journal(sh.shard), ec));
    std::optional<detail::ProgressRecord> p;
    try {
      if (const auto text = detail::read_text_nofollow(d.progress(sh.shard), 1u << 16)) {
        std::string why;
        p = detail::decode_progress(*text, &why);
        if (!p) st.warnings.push_back(d.progress(sh.shard).string() + ":" + why);
      }
    } catch (const SweepError& e) {
      p.reset();  // unreadable progress: shown as not running, and said
      st.warnings.push_back(e.what());
    }
    if (p) {
      sh.started = true;
      sh.host = p->host;
      sh.since_update_s = now - p->updated_unix_s;
      const double session_s = p->updated_unix_s - p->started_unix_s;
      if (session_s > 0.0) sh.rate_per_s = static_cast<double>(p->run) / session_s;
      // A live run rewrites its progress file every few seconds.
      sh.running = !p->finished && sh.since_update_s < 120.0 && sh.done < sh.total &&
                   !detail::process_gone_on_this_host(p->host, p->pid);
      if (sh.running && sh.rate_per_s > 0.0)
        sh.eta_s = static_cast<double>(sh.total - sh.done) / sh.rate_per_s;
    }
    if (sh.running && std::isfinite(sh.eta_s))
      st.eta_s = std::isfinite(st.eta_s) ? std::max(st.eta_s, sh.eta_s) : sh.eta_s;
    st.shards.push_back(std::move(sh));
  }
  st.h5_complete = sweep_h5_complete(spec, dir);
  for (auto& w : c.skipped) st.warnings.push_back(std::move(w));
  return st;
}

bool sweep_h5_complete(const SweepSpec& spec, const fs::path& dir) {
  const fs::path h5 = SweepDir{dir}.h5();
  try {
    std::error_code ec;
    if (!fs::is_regular_file(fs::symlink_status(h5, ec))) return false;
    H5Reader r(h5);
    return r.attr_int("/", "complete") == 1 && r.attr_string("/", "sweep_hash") == spec.hash() &&
           r.attr_int("/", "instances") == static_cast<std::int64_t>(spec.instances());
  } catch (const std::exception&) {
    return false;  // unreadable or another layout: not complete
  }
}

}  // namespace skyrelay::cosim
