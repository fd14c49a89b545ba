// Slurm job arrays for sweeps (layout in sweep_slurm.hpp).

#include "skyrelay/cosim/sweep_slurm.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sweep_files.hpp"

extern char** environ;

namespace skyrelay::cosim {
namespace fs = std::filesystem;
namespace {

constexpr int kDefaultMaxTasks = 100;
constexpr int kSlurmDefaultMaxArraySize = 1001;

struct Process {
  int exit_code = -1;
  std::string out, err;
};

/// Runs argv[0] from PATH with no shell, capturing stdout and stderr.
Process run_process(const std::vector<std::string>& argv) {
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0)
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    throw std::runtime_error("pipe: " + std::string(std::strerror(errno)));
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, out_pipe[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], STDERR_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &fa, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  Process p;
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    p.exit_code = 127;
    p.err = argv[0] + ": " + std::strerror(rc);
    return p;
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&p.out, &p.err};
  int open_fds = 2;
  char buf[4096];
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || (fds[k].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t n = ::read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[k]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  p.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return p;
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

Process must_run(const std::vector<std::string>& argv) {
  Process p = run_process(argv);
  if (p.exit_code != 0) {
    std::string cmd;
    for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
    throw std::runtime_error(cmd + " failed (exit " + std::to_string(p.exit_code) +
                             "): " + trim(p.err.empty() ? p.out : p.err));
  }
  return p;
}

/// Single-quoted for bash: nothing inside is expanded.
std::string sh_quote(const std::string& s) {
  std::string out = "'";
  for (const char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out.push_back(c);
    }
  }
  return out + "'";
}

/// #SBATCH lines cannot quote: a path there must be plain. '%' is Slurm's pattern escape.
void check_plain_path(const fs::path& p, const std::string& what) {
  const std::string s = p.string();
  if (s.find_first_of(" \t\n\r'\"%\\$`") != std::string::npos) {
    throw SweepError("--slurm: " + what + " '" + s +
                     "' has a space, quote, '%', '$' or backslash, which #SBATCH lines cannot "
                     "carry; choose a plain path");
  }
}

std::string job_name(const std::string& sweep_name) {
  std::string n = "skyrelay-";
  for (const char c : sweep_name)
    n.push_back(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ? c : '_');
  return n.substr(0, 64);
}

/// [D-]HH:MM:SS, as sbatch --time takes it.
bool is_slurm_time(const std::string& t) {
  std::size_t i = 0;
  const auto digits = [&](std::size_t lo, std::size_t hi) {
    std::size_t n = 0;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i, ++n;
    return n >= lo && n <= hi;
  };
  if (const auto dash = t.find('-'); dash != std::string::npos) {
    if (!digits(1, 3) || i != dash) return false;
    ++i;
  }
  if (!digits(1, 2) || i >= t.size() || t[i++] != ':') return false;
  if (!digits(2, 2) || i >= t.size() || t[i++] != ':') return false;
  return digits(2, 2) && i == t.size();
}

/// A partition or account name: letters, digits and _ . + -, at most 128.
bool is_slurm_name(const std::string& n) {
  return !n.empty() && n.size() <= 128 && std::all_of(n.begin(), n.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '+' ||
           c == '-';
  });
}

void check_options(const SlurmOptions& o) {
  if (o.tasks < 0 || o.tasks > static_cast<int>(kMaxShards)) {
    throw SweepError("--tasks: expected an integer in [1, " + std::to_string(kMaxShards) +
                     "], got " + std::to_string(o.tasks));
  }
  if (o.cpus_per_task < 1 || o.cpus_per_task > 4096) {
    throw SweepError("--cpus-per-task: expected an integer in [1, 4096], got " +
                     std::to_string(o.cpus_per_task));
  }
  if (!o.time.empty() && !is_slurm_time(o.time)) {
    throw SweepError("--time: expected [D-]HH:MM:SS (e.g. 04:00:00), got '" + o.time + "'");
  }
  if (!o.partition.empty() && !is_slurm_name(o.partition)) {
    throw SweepError("--partition: expected a Slurm partition name, got '" + o.partition + "'");
  }
  if (!o.account.empty() && !is_slurm_name(o.account)) {
    throw SweepError("--account: expected a Slurm account name, got '" + o.account + "'");
  }
}

std::string header(const std::string& name, const fs::path& workdir, const SlurmOptions& o,
                   const std::string& output) {
  std::string h = "#!/bin/bash\n#SBATCH --job-name=" + name +
                  "\n#SBATCH --chdir=" + workdir.string() + "\n#SBATCH --output=" + output + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.account.empty()) h += "#SBATCH --account=" + o.account + "\n";
  return h;
}

std::string sweep_script(const SweepSpec& spec, const fs::path& dir, const SlurmOptions& o,
                         int tasks) {
  std::string s =
      header(job_name(spec.name), o.working_dir, o, (dir / "slurm" / "task-%A_%a.out").string());
  s += "#SBATCH --array=0-" + std::to_string(tasks - 1) + "\n";
  s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  s += "# skyrelay sweep " + spec.name + ": " + std::to_string(spec.instances()) +
       " instances in " + std::to_string(tasks) +
       " shards. Task t runs shard t/N; submitting again through `skyrelay sweep --slurm` "
       "resubmits only unfinished shards.\n";
  s += "set -euo pipefail\n";
  s += "exec " + sh_quote(o.skyrelay_exe.string()) + " sweep " + sh_quote(o.sweep_file.string()) +
       " --out " + sh_quote(dir.string()) + " --shard \"${SLURM_ARRAY_TASK_ID}/" +
       std::to_string(tasks) + "\" --jobs \"${SLURM_CPUS_PER_TASK:-1}\" --mc " +
       std::to_string(spec.monte_carlo);
  if (spec.fly) s += " --fly";
  for (const auto& set : spec.set_overrides()) s += " --set " + sh_quote(set);
  s += " --quiet\n";
  return s;
}

std::string merge_script(const SweepSpec& spec, const fs::path& dir, const SlurmOptions& o) {
  std::string s = header(job_name(spec.name) + "-merge", o.working_dir, o,
                         (dir / "slurm" / "merge-%j.out").string());
  s += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  s += "# Builds sweep.h5 from every shard's journal; submitted --dependency=afterok on the "
       "array.\nset -euo pipefail\n";
  s +=
      "exec " + sh_quote(o.skyrelay_exe.string()) + " sweep merge " + sh_quote(dir.string()) + "\n";
  return s;
}

struct Record {
  std::string kind, job_id;
  int tasks = 0;
};

std::vector<Record> read_records(const fs::path& dir) {
  std::vector<Record> out;
  const auto text = detail::read_text_nofollow(dir / "slurm" / "submissions.txt", 1u << 24);
  if (!text) return out;
  std::istringstream in(*text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    Record r;
    std::string key;
    ls >> r.kind >> r.job_id;
    while (ls >> key) {
      if (key == "tasks") ls >> r.tasks;
    }
    if ((r.kind == "array" || r.kind == "merge") && !r.job_id.empty()) out.push_back(r);
  }
  return out;
}

void append_records(const fs::path& dir, const std::vector<std::string>& lines) {
  const fs::path file = dir / "slurm" / "submissions.txt";
  std::string text = detail::read_text_nofollow(file, 1u << 24).value_or("");
  for (const auto& l : lines) text += l + "\n";
  detail::write_text_atomic(file, text);
}

int read_max_array_size(bool& known) {
  known = false;
  const Process p = run_process({"scontrol", "show", "config"});
  if (p.exit_code != 0) return kSlurmDefaultMaxArraySize;
  // A line "MaxArraySize            = 1001".
  std::istringstream in(p.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string key, eq;
    long value = 0;
    if (ls >> key >> eq >> value && key == "MaxArraySize" && eq == "=" && value >= 1) {
      known = true;
      return static_cast<int>(std::min<long>(value, kMaxShards));
    }
  }
  return kSlurmDefaultMaxArraySize;
}

/// Jobs of this user still in the queue: job id -> state, and array job id -> its tasks'.
struct Queue {
  std::map<std::string, std::string> jobs;                   ///< "123" or "123_4" -> state
  std::map<std::string, std::map<int, std::string>> arrays;  ///< "123" -> task -> state
};

Queue read_queue() {
  // %i job id ("12_3" for array tasks), %F array job id, %K array task id, %T state.
  const Process p = must_run({"squeue", "-h", "-r", "--me", "-o", "%i|%F|%K|%T"});
  Queue q;
  std::istringstream in(p.out);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    for (std::string x; std::getline(ls, x, '|');) f.push_back(trim(x));
    if (f.size() != 4) continue;
    q.jobs[f[0]] = f[3];
    if (f[2] != "N/A") {
      try {
        q.arrays[f[1]][std::stoi(f[2])] = f[3];
      } catch (const std::exception&) {
        continue;
      }
    }
  }
  return q;
}

std::string parsable_job_id(const std::string& out) {
  std::string id = trim(out);
  id = id.substr(0, id.find(';'));  // "id;cluster" on multi-cluster setups
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("sbatch printed no job id: '" + trim(out) + "'");
  }
  return id;
}

}  // namespace

std::string slurm_array_list(const std::vector<int>& ids) {
  return detail::ranges_text(ids, ",");
}

int last_slurm_task_count(const fs::path& out_dir) {
  int n = 0;
  try {
    for (const Record& r : read_records(out_dir))
      if (r.kind == "array" && r.tasks > 0) n = r.tasks;
  } catch (const SweepError&) {
    return 0;
  }
  return n;
}

SlurmSubmission submit_slurm(const SweepSpec& spec, const fs::path& out_dir_in,
                             const SlurmOptions& options_in) {
  SlurmOptions o = options_in;
  check_options(o);
  std::error_code ec;
  const fs::path dir = fs::absolute(out_dir_in, ec).lexically_normal();
  o.skyrelay_exe = fs::absolute(o.skyrelay_exe, ec);
  if (o.working_dir.empty()) o.working_dir = fs::current_path(ec);
  o.working_dir = fs::absolute(o.working_dir, ec);
  check_plain_path(dir, "output folder");
  check_plain_path(o.working_dir, "working folder");

  SlurmSubmission sub;
  sub.max_array_size = o.dry_run && run_process({"scontrol", "--version"}).exit_code != 0
                           ? kSlurmDefaultMaxArraySize
                           : read_max_array_size(sub.max_array_size_read);
  const auto instances = static_cast<int>(std::min<std::size_t>(spec.instances(), kMaxShards));
  int tasks = o.tasks > 0 ? o.tasks : last_slurm_task_count(dir);
  if (tasks <= 0) tasks = std::min(instances, kDefaultMaxTasks);
  if (tasks > instances) {
    sub.notes.push_back("--tasks " + std::to_string(tasks) + " is more than the " +
                        std::to_string(instances) + " instances: using " +
                        std::to_string(instances));
    tasks = instances;
  }
  if (tasks > sub.max_array_size) {
    sub.notes.push_back("the cluster's MaxArraySize is " + std::to_string(sub.max_array_size) +
                        ": using " + std::to_string(sub.max_array_size) + " tasks, not " +
                        std::to_string(tasks));
    tasks = sub.max_array_size;
  }
  if (!sub.max_array_size_read) {
    sub.notes.push_back("MaxArraySize not readable from `scontrol show config`: assumed " +
                        std::to_string(kSlurmDefaultMaxArraySize) + " (Slurm's default)");
  }
  sub.tasks = tasks;

  fs::create_directories(dir / "slurm", ec);
  if (ec) throw SweepError(dir.string() + ": cannot create slurm folder: " + ec.message());
  write_sweep_dir_spec(spec, dir);
  sub.sweep_script = dir / "slurm" / "sweep.sbatch";
  sub.merge_script = dir / "slurm" / "merge.sbatch";
  detail::write_text_atomic(sub.sweep_script, sweep_script(spec, dir, o, tasks));
  detail::write_text_atomic(sub.merge_script, merge_script(spec, dir, o));

  const Collected c = collect_journals(spec, dir);
  std::vector<char> unfinished(static_cast<std::size_t>(tasks), 0);
  for (std::size_t i = 0; i < c.done.size(); ++i) {
    if (!c.done[i]) unfinished[static_cast<std::size_t>(shard_of(spec, i, tasks))] = 1;
  }
  for (int t = 0; t < tasks; ++t)
    if (unfinished[static_cast<std::size_t>(t)]) sub.unfinished.push_back(t);
  if (o.dry_run) {
    sub.submitted = sub.unfinished;  // what a submission would run
    return sub;
  }

  // What an earlier submission still has in the queue.
  const Queue q = read_queue();
  const std::vector<Record> records = read_records(dir);
  std::set<int> queued;
  std::vector<std::string> queued_deps;
  for (const Record& r : records) {
    if (r.kind != "array") continue;
    const auto it = q.arrays.find(r.job_id);
    if (it == q.arrays.end()) continue;
    for (const auto& [task, state] : it->second) {
      if (r.tasks != tasks) {
        sub.notes.push_back("array job " + r.job_id + " (" + std::to_string(r.tasks) +
                            " shards) still has task " + std::to_string(task) + " " + state +
                            "; its results count when it finishes");
        continue;
      }
      queued.insert(task);
      queued_deps.push_back(r.job_id + "_" + std::to_string(task));
    }
  }
  sub.queued.assign(queued.begin(), queued.end());
  for (const int t : sub.unfinished)
    if (queued.count(t) == 0) sub.submitted.push_back(t);

  if (sub.unfinished.empty() && sweep_h5_complete(spec, dir)) {
    sub.nothing_to_do = true;
    return sub;
  }
  // A merge job still waiting depends on the old array; it is replaced by one that waits
  // for everything now queued.
  for (const Record& r : records) {
    if (r.kind != "merge") continue;
    const auto it = q.jobs.find(r.job_id);
    if (it == q.jobs.end() || it->second != "PENDING") continue;
    must_run({"scancel", r.job_id});
    sub.cancelled.push_back(r.job_id);
  }
  std::vector<std::string> lines;
  std::string dependency;
  if (!sub.submitted.empty()) {
    const std::string array = slurm_array_list(sub.submitted);
    const Process p =
        must_run({"sbatch", "--parsable", "--array=" + array, sub.sweep_script.string()});
    sub.array_job_id = parsable_job_id(p.out);
    lines.push_back("array " + sub.array_job_id + " tasks " + std::to_string(tasks) + " shards " +
                    array);
    dependency = "afterok:" + sub.array_job_id;
  }
  for (const auto& d : queued_deps) dependency += (dependency.empty() ? "afterok:" : ":") + d;
  std::vector<std::string> merge_argv{"sbatch", "--parsable"};
  if (!dependency.empty()) merge_argv.push_back("--dependency=" + dependency);
  merge_argv.push_back(sub.merge_script.string());
  const Process m = must_run(merge_argv);
  sub.merge_job_id = parsable_job_id(m.out);
  lines.push_back("merge " + sub.merge_job_id + " after " +
                  (dependency.empty() ? std::string("none") : dependency));
  append_records(dir, lines);
  return sub;
}

}  // namespace skyrelay::cosim
