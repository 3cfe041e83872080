#include "daasim/pipeline/external_detector.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "daasim/core/error.h"

extern char** environ;

namespace daasim::pipeline {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Milliseconds left to `deadline_s`, for poll (at least 0).
int MsLeft(double deadline_s) {
  return static_cast<int>(std::max(0.0, std::ceil((deadline_s - Now()) * 1e3)));
}

std::string Seconds(double s) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g s", s);
  return b;
}

// A write to a program that has exited raises SIGPIPE, whose default action ends daasim.
// While this lives, SIGPIPE is blocked in this thread, and one raised here is consumed
// before the mask is restored (the write sees EPIPE instead).
class SigpipeGuard {
 public:
  SigpipeGuard() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
  }
  ~SigpipeGuard() {
    if (!was_pending_) {
      sigset_t pending;
      sigpending(&pending);
      if (sigismember(&pending, SIGPIPE) == 1) {
        const timespec zero{0, 0};
        while (sigtimedwait(&pipe_, nullptr, &zero) < 0 && errno == EINTR) {
        }
      }
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  SigpipeGuard(const SigpipeGuard&) = delete;
  SigpipeGuard& operator=(const SigpipeGuard&) = delete;

 private:
  sigset_t pipe_, old_;
  bool was_pending_ = false;
};

bool ParseInt(const std::string& s, long long* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtoll(s.c_str(), &end, 10);
  return errno == 0 && end == s.c_str() + s.size();
}

bool ParseFinite(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(*v);
}

}  // namespace

std::vector<ExternalDetection> ParseExternalAnswer(const std::string& line, int index, int width,
                                                   int height, const std::string& where) {
  auto garbage = [&](const std::string& why) {
    throw Error("external detector's answer for frame " + std::to_string(index) + " " + why +
                    " (protocol: '<frame> <n> [<x> <y> <score>]...', "
                    "docs/external_detector.md)",
                line, where);
  };
  std::string text = line;
  if (!text.empty() && text.back() == '\r') text.pop_back();
  if (text.find('\0') != std::string::npos) garbage("holds a NUL byte");
  std::istringstream in(text);
  std::vector<std::string> tokens;
  for (std::string t; in >> t;) tokens.push_back(t);
  if (tokens.size() < 2) garbage("is not '<frame> <n> ...'");
  long long k = 0, n = 0;
  if (!ParseInt(tokens[0], &k)) garbage("does not start with the frame number");
  if (k != index) {
    throw Error("external detector answered for frame " + tokens[0] + " when sent frame " +
                    std::to_string(index),
                line, where);
  }
  if (!ParseInt(tokens[1], &n) || n < 0) garbage("has no detection count (an integer >= 0)");
  if (tokens.size() != 2 + 3 * static_cast<size_t>(std::min<long long>(n, 1 << 24))) {
    garbage("has " + std::to_string(tokens.size() - 2) + " values after the count " +
            std::to_string(n) + ", not " + std::to_string(3 * n));
  }
  std::vector<ExternalDetection> out(static_cast<size_t>(n));
  for (size_t i = 0; i < out.size(); ++i) {
    ExternalDetection& d = out[i];
    if (!ParseFinite(tokens[2 + 3 * i], &d.x) || !ParseFinite(tokens[3 + 3 * i], &d.y) ||
        !ParseFinite(tokens[4 + 3 * i], &d.score)) {
      garbage("has a value that is not a finite number in detection " + std::to_string(i + 1));
    }
    const long col = std::lround(d.x), row = std::lround(d.y);
    if (col < 0 || row < 0 || col >= width || row >= height) {
      garbage("puts detection " + std::to_string(i + 1) + " outside the " + std::to_string(width) +
              "x" + std::to_string(height) + " image");
    }
  }
  return out;
}

DetectorProcess::DetectorProcess(std::vector<std::string> command, double timeout_s,
                                 double startup_timeout_s)
    : command_(std::move(command)), timeout_s_(timeout_s), startup_timeout_s_(startup_timeout_s) {
  DAASIM_REQUIRE(!command_.empty(), "detector.external.command", "", "give the program to run");
  int in[2] = {-1, -1}, out[2] = {-1, -1};
  if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) {
    for (int fd : {in[0], in[1], out[0], out[1]}) {
      if (fd >= 0) ::close(fd);
    }
    throw Error("cannot start external detector: " + std::string(std::strerror(errno)), "",
                command_[0]);
  }
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_adddup2(&actions, in[0], STDIN_FILENO);
  ::posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  // Its own process group: Ctrl-C reaches daasim alone, which then ends the program by
  // closing its stdin. Default signal handling and an empty mask whatever ours are.
  posix_spawnattr_t attr;
  ::posix_spawnattr_init(&attr);
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGPIPE);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  ::posix_spawnattr_setsigmask(&attr, &none);
  ::posix_spawnattr_setsigdefault(&attr, &defaults);
  ::posix_spawnattr_setpgroup(&attr, 0);
  ::posix_spawnattr_setflags(
      &attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETPGROUP);
  std::vector<char*> args;
  for (const std::string& a : command_) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int err = ::posix_spawnp(&pid, args[0], &actions, &attr, args.data(), environ);
  ::posix_spawn_file_actions_destroy(&actions);
  ::posix_spawnattr_destroy(&attr);
  ::close(in[0]);
  ::close(out[1]);
  if (err != 0) {
    ::close(in[1]);
    ::close(out[0]);
    throw Error("cannot start external detector: " + std::string(std::strerror(err)), "",
                command_[0]);
  }
  pid_ = pid;
  to_child_ = in[1];
  from_child_ = out[0];
  ::fcntl(to_child_, F_SETFL, ::fcntl(to_child_, F_GETFL) | O_NONBLOCK);
  ::fcntl(from_child_, F_SETFL, ::fcntl(from_child_, F_GETFL) | O_NONBLOCK);
}

DetectorProcess::~DetectorProcess() { Stop(false); }

void DetectorProcess::Stop(bool kill_now) {
  if (to_child_ >= 0) ::close(to_child_);
  to_child_ = -1;
  if (pid_ > 0) {
    // Closed stdin is the program's cue to exit; give it a moment, then kill it.
    int status = 0;
    const double until = Now() + (kill_now ? 0.0 : 2.0);
    pid_t r = 0;
    while ((r = ::waitpid(pid_, &status, WNOHANG)) == 0 && Now() < until) {
      ::usleep(2000);
    }
    if (r == 0) {
      ::kill(pid_, SIGKILL);
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
    }
    pid_ = -1;
  }
  if (from_child_ >= 0) ::close(from_child_);
  from_child_ = -1;
}

void DetectorProcess::Fail(const std::string& what, const std::string& value) {
  failed_ = true;
  Stop(true);
  throw Error(what, value, command_[0]);
}

void DetectorProcess::FailEnded(int index) {
  // Its stdout closed or its stdin refused a write: it has exited or is about to.
  failed_ = true;
  if (to_child_ >= 0) ::close(to_child_);
  to_child_ = -1;
  int status = 0;
  pid_t r = 0;
  const double until = Now() + 1.0;
  while ((r = ::waitpid(pid_, &status, WNOHANG)) == 0 && Now() < until) ::usleep(2000);
  std::string how;
  if (r == pid_ && WIFEXITED(status)) {
    how = "exited with status " + std::to_string(WEXITSTATUS(status));
  } else if (r == pid_ && WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    how = "was killed by signal " + std::to_string(sig) + " (" + ::strsignal(sig) + ")";
  } else {
    how = "closed its stdout";
  }
  if (r == pid_) pid_ = -1;
  Stop(true);
  throw Error("external detector " + how + " before answering frame " + std::to_string(index), "",
              command_[0]);
}

bool DetectorProcess::WriteAll(const char* data, size_t size, double deadline_s) {
  SigpipeGuard guard;
  while (size > 0) {
    const ssize_t n = ::write(to_child_, data, size);
    if (n > 0) {
      data += n;
      size -= static_cast<size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EPIPE) return false;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      Fail("cannot write to external detector: " + std::string(std::strerror(errno)), "");
    }
    // Also take what it says meanwhile: an answer line before it has read the frame
    // (garbage, typically) ends the write.
    pollfd p[2] = {{to_child_, POLLOUT, 0}, {from_child_, POLLIN, 0}};
    const int r = ::poll(p, 2, MsLeft(deadline_s));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) Fail("poll failed: " + std::string(std::strerror(errno)), "");
    if (r == 0) return true;  // out of time: ReadLine reports the timeout
    if (p[1].revents & (POLLIN | POLLHUP | POLLERR)) {
      char buf[4096];
      const ssize_t got = ::read(from_child_, buf, sizeof(buf));
      if (got > 0) buffer_.append(buf, static_cast<size_t>(got));
      if (got == 0 || buffer_.find('\n') != std::string::npos) return false;
    }
    if (p[0].revents & (POLLERR | POLLHUP)) return false;
  }
  return true;
}

std::string DetectorProcess::ReadLine(double deadline_s, int index) {
  constexpr size_t kMaxLine = 1 << 20;
  for (;;) {
    const size_t eol = buffer_.find('\n');
    if (eol != std::string::npos) {
      std::string line = buffer_.substr(0, eol);
      buffer_.erase(0, eol + 1);
      return line;
    }
    if (buffer_.size() > kMaxLine) {
      Fail("external detector's answer for frame " + std::to_string(index) +
               " is a line longer than 1 MiB",
           buffer_);
    }
    pollfd p{from_child_, POLLIN, 0};
    const int r = ::poll(&p, 1, MsLeft(deadline_s));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) Fail("poll failed: " + std::string(std::strerror(errno)), "");
    if (r == 0) {
      const double limit = timeout_s_ + (width_ < 0 || index == 0 ? startup_timeout_s_ : 0.0);
      Fail("external detector did not answer frame " + std::to_string(index) + " within " +
               Seconds(limit) + " (detector.external.timeout_s)",
           buffer_.empty() ? "" : buffer_);
    }
    char buf[4096];
    const ssize_t n = ::read(from_child_, buf, sizeof(buf));
    if (n > 0) {
      buffer_.append(buf, static_cast<size_t>(n));
    } else if (n == 0) {
      FailEnded(index);
    } else if (errno != EINTR && errno != EAGAIN && errno != EWOULDBLOCK) {
      Fail("cannot read from external detector: " + std::string(std::strerror(errno)), "");
    }
  }
}

std::vector<ExternalDetection> DetectorProcess::Exchange(int index, double t_s,
                                                         const Image8& image) {
  if (failed_) throw Error("external detector failed earlier", "", command_[0]);
  const bool first = width_ < 0;
  if (first) {
    width_ = image.width();
    height_ = image.height();
  }
  if (image.width() != width_ || image.height() != height_) {
    Fail("frame size changed from " + std::to_string(width_) + "x" + std::to_string(height_),
         std::to_string(image.width()) + "x" + std::to_string(image.height()));
  }
  const double deadline = Now() + timeout_s_ + (first ? startup_timeout_s_ : 0.0);
  char header[128];
  std::string head;
  if (first) {
    std::snprintf(header, sizeof(header), "daasim-detector %d %d %d\n", kExternalProtocolVersion,
                  width_, height_);
    head = header;
  }
  std::snprintf(header, sizeof(header), "frame %d %.6f\n", index, t_s);
  head += header;
  // Rows are contiguous (Image8 has no padding): the frame is one block.
  const char* pixels = reinterpret_cast<const char*>(image.data());
  const size_t bytes = static_cast<size_t>(width_) * static_cast<size_t>(height_);
  if (!WriteAll(head.data(), head.size(), deadline) || !WriteAll(pixels, bytes, deadline)) {
    // Refused: what it said before it went names the problem (garbage, another frame);
    // else its stdout's end names the exit.
    const std::string said = ReadLine(Now() + 1.0, index);
    try {
      ParseExternalAnswer(said, index, width_, height_, command_[0]);
    } catch (const Error&) {
      failed_ = true;
      Stop(true);
      throw;
    }
    Fail("external detector answered frame " + std::to_string(index) + " before reading all of it",
         said);
  }
  const std::string line = ReadLine(deadline, index);
  try {
    return ParseExternalAnswer(line, index, width_, height_, command_[0]);
  } catch (const Error&) {
    failed_ = true;
    Stop(true);
    throw;
  }
}

ExternalDetector::ExternalDetector(const ExternalDetectorConfig& config)
    : config_(config), process_(config.command, config.timeout_s, config.startup_timeout_s) {}

void ExternalDetector::Step(const DetectorInput& in) {
  const bool frame = config_.input == ExternalDetectorConfig::Input::kFrame;
  DAASIM_REQUIRE(!frame || in.frame, "detector.external.input", "frame",
                 "this command gives the detectors the CMO output only: use input: cmo");
  const Image8& image = frame ? *in.frame : in.cmo;
  detections_ = process_.Exchange(in.index, in.t_s, image);
  if (map_.width() != image.width() || map_.height() != image.height()) {
    map_ = ImageF(image.width(), image.height());
  }
  std::fill(map_.data(), map_.data() + map_.size(), 0.0f);
  estimate_ = {};
  bool any = false;
  for (const ExternalDetection& d : detections_) {
    const int col = static_cast<int>(std::lround(d.x)), row = static_cast<int>(std::lround(d.y));
    if (in.valid && in.valid->at(row, col) == 0) continue;  // no source data there
    float& m = map_.at(row, col);
    m = std::max(m, static_cast<float>(d.score));
    if (!any || d.score > estimate_.statistic) estimate_ = {d.score, row, col};
    any = true;
  }
}

eval::FrameScore ExternalDetector::Score(const eval::TruthSample& truth,
                                         const eval::EvalConfig& config) const {
  return eval::ScoreFrame(map_, truth, estimate_, config_.threshold, config);
}

}  // namespace daasim::pipeline
