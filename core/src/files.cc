#include "daasim/core/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <vector>

#include "daasim/core/error.h"
#include "daasim/core/process.h"

namespace daasim {
namespace fs = std::filesystem;
namespace {

std::string Reason(int err) { return std::strerror(err); }

// Closes the descriptor on every path out of a scope.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  // Closes now and returns close()'s errno (0 when it succeeded).
  int Close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }

 private:
  int fd_;
};

}  // namespace

std::string ReadFile(const std::string& path) {
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    const int err = errno;
    if (err == ENOENT) throw Error("no such file", "", path);
    throw Error("cannot open file: " + Reason(err), "", path);
  }
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) throw Error("cannot open file: " + Reason(errno), "", path);
  if (S_ISDIR(st.st_mode)) throw Error("is a directory, expected a file", "", path);
  std::string text;
  if (S_ISREG(st.st_mode) && st.st_size > 0) text.reserve(static_cast<size_t>(st.st_size));
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd.get(), buf, sizeof(buf));
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error("cannot read file: " + Reason(errno), "", path);
    }
    text.append(buf, static_cast<size_t>(n));
  }
  return text;
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  RemoveStaleSiblings(path, ".tmp-");
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666));
  if (fd.get() < 0) throw Error("cannot write file: " + Reason(errno), "", path);
  // From here every failure removes the temporary file before it throws.
  const auto fail = [&](const std::string& what, int err) {
    ::unlink(tmp.c_str());
    throw Error(what + ": " + Reason(err), "", path);
  };
  for (size_t done = 0; done < contents.size();) {
    const ssize_t n = ::write(fd.get(), contents.data() + done, contents.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed", n < 0 ? errno : EIO);
    done += static_cast<size_t>(n);
  }
  // The data reaches the disk before the name does: a crash then leaves the old file.
  if (::fsync(fd.get()) != 0) fail("write failed", errno);
  if (const int err = fd.Close()) fail("write failed", err);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot move file into place", errno);
}

void RemoveStaleSiblings(const std::string& path, const std::string& tag) {
  fs::path p(path);
  while (!p.empty() && !p.has_filename()) p = p.parent_path();  // "dir/" names dir
  const std::string prefix = p.filename().string() + tag;
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::vector<fs::path> stale;
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const char* first = name.data() + prefix.size();
    const char* last = name.data() + name.size();
    long long pid = 0;
    const auto [rest, err] = std::from_chars(first, last, pid);
    // Only "<prefix><digits>" names are ours; a number too big for a pid names no process.
    if (rest != last || *first < '0' || *first > '9') continue;
    const bool too_big = err == std::errc::result_out_of_range;
    if (!too_big && (err != std::errc() || pid <= 0 || pid == ::getpid() || ProcessExists(pid))) {
      continue;
    }
    stale.push_back(it->path());
  }
  for (const fs::path& s : stale) fs::remove_all(s, ec);
}

}  // namespace daasim
