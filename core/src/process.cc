#include "daasim/core/process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "daasim/core/error.h"

extern char** environ;

namespace daasim {
namespace {

// posix_spawn_file_actions_t with its destroy on every path out.
class FileActions {
 public:
  FileActions() { ::posix_spawn_file_actions_init(&a_); }
  ~FileActions() { ::posix_spawn_file_actions_destroy(&a_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &a_; }

 private:
  posix_spawn_file_actions_t a_;
};

}  // namespace

ProcessResult RunProcess(const std::vector<std::string>& argv, bool capture_output) {
  DAASIM_CHECK(!argv.empty());
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  FileActions actions;
  ::posix_spawn_file_actions_addopen(actions.get(), STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  int pipe_fds[2] = {-1, -1};
  if (capture_output) {
    if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
      throw Error("cannot start program: " + std::string(std::strerror(errno)), "", argv[0]);
    }
    ::posix_spawn_file_actions_adddup2(actions.get(), pipe_fds[1], STDOUT_FILENO);
    ::posix_spawn_file_actions_adddup2(actions.get(), pipe_fds[1], STDERR_FILENO);
  }
  pid_t pid = -1;
  const int spawn_err = ::posix_spawnp(&pid, args[0], actions.get(), nullptr, args.data(), environ);
  if (capture_output) ::close(pipe_fds[1]);
  ProcessResult r;
  if (spawn_err != 0) {
    if (capture_output) ::close(pipe_fds[0]);
    throw Error("cannot start program: " + std::string(std::strerror(spawn_err)), "", argv[0]);
  }
  if (capture_output) {
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(pipe_fds[0], buf, sizeof(buf));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      r.output.append(buf, static_cast<size_t>(n));
    }
    ::close(pipe_fds[0]);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      throw Error("lost track of program: " + std::string(std::strerror(errno)), "", argv[0]);
    }
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

bool ProcessExists(long long pid) {
  if (pid <= 0 || pid != static_cast<pid_t>(pid)) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH;
}

}  // namespace daasim
