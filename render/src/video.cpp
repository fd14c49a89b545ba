// H.264 through the ffmpeg program: fork/exec with raw RGB frames on its stdin. No shell,
// so output paths need no quoting.

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <vector>

#include "skyrelay/render/renderer.hpp"

extern char** environ;

namespace skyrelay::render {

namespace {

/// A write to a pipe whose reader died raises SIGPIPE, which kills a process that does not
/// ignore it. A library must not change process-wide signal dispositions, so SIGPIPE is
/// blocked in the calling thread around the write, and the one the write raised is consumed:
/// the caller sees EPIPE and a RenderError, whatever the process does with SIGPIPE.
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigemptyset(&pending);
    // One already pending (not ours) is left for the process to handle.
    was_pending_ = sigpending(&pending) == 0 && sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
  }
  ~SigpipeBlock() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;

  /// After a write failed with EPIPE: takes back the SIGPIPE it raised, if one is pending.
  void consume() {
    if (was_pending_) return;
    const int saved = errno;
    const timespec zero{};
    while (sigtimedwait(&pipe_, nullptr, &zero) < 0 && errno == EINTR) {
    }
    errno = saved;
  }

 private:
  sigset_t pipe_{}, old_{};
  bool was_pending_ = false;
};

}  // namespace

std::string VideoEncoder::find_ffmpeg() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/ffmpeg";
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return {};
}

VideoEncoder::VideoEncoder(const std::string& ffmpeg, const std::string& path, int width_px,
                           int height_px, double fps)
    : width_px_(width_px), height_px_(height_px), path_(path) {
  int fds[2];
  if (::pipe(fds) != 0)
    throw RenderError("cannot create a pipe to ffmpeg: " + std::string(std::strerror(errno)));
  ::fcntl(fds[1], F_SETFD, FD_CLOEXEC);
  std::ostringstream size, rate;
  size << width_px << "x" << height_px;
  rate.precision(10);
  rate << fps;
  // yuv420p for players; the pad keeps odd sizes legal for 4:2:0 subsampling.
  std::vector<std::string> args = {
      ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-y", "-f", "rawvideo", "-pix_fmt",
      "rgb24", "-s", size.str(), "-r", rate.str(), "-i", "pipe:0", "-vf",
      "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast", "-crf", "20",
      "-pix_fmt", "yuv420p", "-movflags", "+faststart",
      // file: so that no path is read as an option ("-x.mp4")
      // or another protocol ("rtmp:x.mp4").
      "file:" + path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (rc != 0) {
    ::close(fds[1]);
    throw RenderError("cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  pid_ = pid;
  fd_ = fds[1];
}

VideoEncoder::~VideoEncoder() {
  if (fd_ >= 0) ::close(fd_);
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
}

void VideoEncoder::add(const Image& frame) {
  if (fd_ < 0) throw RenderError("video encoder already finished");
  if (frame.width != width_px_ || frame.height != height_px_) {
    throw RenderError("video frame size changed");
  }
  const auto* p = frame.rgb.data();
  std::size_t left = frame.rgb.size();
  int error = 0;
  {
    SigpipeBlock block;
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        error = errno;
        if (error == EPIPE) block.consume();
        break;
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
  }
  if (error != 0) {
    const std::string why = std::strerror(error);
    reap();  // reports ffmpeg's exit status if that is why
    throw RenderError("ffmpeg stopped reading frames (" + why + ") writing " + path_);
  }
  ++frames_;
}

bool mp4_complete(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  bool ftyp = false, moov = false, mdat = false;
  std::uint64_t at = 0;
  while (at < file_size) {
    unsigned char h[16];
    if (file_size - at < 8) return false;
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(reinterpret_cast<char*>(h), 8)) return false;
    std::uint64_t size = (std::uint64_t{h[0]} << 24) | (std::uint64_t{h[1]} << 16) |
                         (std::uint64_t{h[2]} << 8) | h[3];
    const std::string type(reinterpret_cast<const char*>(h + 4), 4);
    std::uint64_t header = 8;
    if (size == 1) {  // 64-bit largesize follows the type
      header = 16;
      if (file_size - at < 16 || !in.read(reinterpret_cast<char*>(h + 8), 8)) return false;
      size = 0;
      for (int i = 8; i < 16; ++i) size = (size << 8) | h[i];
      if (size < 16) return false;
    } else if (size == 0) {
      size = file_size - at;  // the last box runs to the end of the file
    } else if (size < 8) {
      return false;
    }
    if (size > file_size - at) return false;  // claims bytes the file does not have
    ftyp = ftyp || type == "ftyp";
    moov = moov || type == "moov";
    // Media data, not only its header: a video of no frame has an empty mdat.
    mdat = mdat || (type == "mdat" && size > header);
    at += size;
  }
  return ftyp && moov && mdat;
}

void VideoEncoder::finish() {
  reap();
  if (frames_ == 0) throw RenderError(path_ + ": no frame was encoded");
  if (!mp4_complete(path_)) {
    throw RenderError("ffmpeg wrote an incomplete " + path_ +
                      " (the disk full or the file size limit reached?)");
  }
}

void VideoEncoder::reap() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ <= 0) return;
  int status = 0;
  while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ostringstream o;
    o << "ffmpeg failed writing " << path_ << " (";
    if (WIFEXITED(status)) {
      o << "exit status " << WEXITSTATUS(status);
    } else {
      o << "killed by signal " << WTERMSIG(status);
    }
    o << ")";
    throw RenderError(o.str());
  }
}

}  // namespace skyrelay::render
