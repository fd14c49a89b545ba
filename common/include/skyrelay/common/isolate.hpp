#pragma once
// Runs a function once in a child process first, so that a fault it meets inside a library
// that skyrelay cannot fix (libhdf5 1.10 crashes or loops on some malformed files,
// docs/RELIABILITY.md) ends as an outcome the caller reports instead of killing or hanging
// skyrelay. The caller then does the same work itself, knowing that it survives it.
//
// POSIX fork(): call it while the process has one thread (before any pool starts).

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <system_error>

namespace skyrelay {

enum class IsolatedStatus {
  completed,  ///< the function returned or threw: the process survived it
  crashed,    ///< the child died of a signal, or exited abnormally (a sanitizer report)
  timed_out,  ///< the child ran past the timeout and was killed
};

struct IsolatedOutcome {
  IsolatedStatus status = IsolatedStatus::completed;
  int signal = 0;           ///< crashed by a signal: its number, else 0
  int exit_status = 0;      ///< crashed by exiting abnormally: the status, else 0
  std::string description;  ///< "signal 11 (Segmentation fault)", "exit status 1", ...
};

/// Runs `fn` in a forked child and waits at most `timeout` for it. The child's result and any
/// exception are discarded (the caller repeats the work); only whether the child survived is
/// reported. Throws std::system_error if no child can be started.
template <typename F>
IsolatedOutcome run_isolated(F&& fn, std::chrono::milliseconds timeout) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::system_error(errno, std::generic_category(), "pipe");
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw std::system_error(err, std::generic_category(), "fork");
  }
  if (pid == 0) {
    ::close(fds[0]);
    // What the fault prints (glibc's "free(): invalid pointer", a library's own report) is
    // not the user's business: the parent says what happened.
    if (const int null = ::open("/dev/null", O_WRONLY); null >= 0) {
      ::dup2(null, STDOUT_FILENO);
      ::dup2(null, STDERR_FILENO);
      ::close(null);
    }
    try {
      fn();
    } catch (...) {
      // Survived: the parent will meet the same exception itself.
    }
    // _exit: no atexit handlers or stdio flushes of the parent's state run twice.
    ::_exit(0);
  }
  ::close(fds[1]);
  // The pipe's write end closes when the child exits, however it exits.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool timed_out = false;
  for (;;) {
    // Rounded up, and checked against the deadline again after poll gives up: a truncated
    // wait would kill the child a fraction of a millisecond before its time.
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      timed_out = true;
      break;
    }
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - now);
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r == 0) continue;
    char buf[64];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of file: the child is gone
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  IsolatedOutcome out;
  if (timed_out) {
    out.status = IsolatedStatus::timed_out;
    out.description = "no result after " + std::to_string(timeout.count()) + " ms";
  } else if (WIFSIGNALED(status)) {
    out.status = IsolatedStatus::crashed;
    out.signal = WTERMSIG(status);
    out.description = "signal " + std::to_string(out.signal);
    out.description += " (";
    out.description += ::strsignal(out.signal);
    out.description += ")";
  } else if (WIFEXITED(status) && WEXITSTATUS(status) != 0) {
    out.status = IsolatedStatus::crashed;
    out.exit_status = WEXITSTATUS(status);
    out.description = "exit status " + std::to_string(out.exit_status);
  }
  return out;
}

}  // namespace skyrelay
