#include "daasim/study/results_log.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "daasim/core/error.h"

namespace daasim::study {
namespace fs = std::filesystem;

SweepResults ReadSweepResults(const std::string& dir, bool repair) {
  SweepResults r;
  r.dir = dir;
  const std::string manifest_path = (fs::path(dir) / "manifest.json").string();
  {
    std::ifstream f(manifest_path);
    if (!f) throw Error("not a sweep folder (no manifest.json)", "", dir);
    try {
      r.manifest = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
      throw Error(std::string("manifest is not valid JSON: ") + e.what(), "", manifest_path);
    }
    if (!r.manifest.is_object()) throw Error("manifest is not a JSON object", "", manifest_path);
  }
  const int cases = r.manifest.value("cases", -1);
  const std::string path = (fs::path(dir) / "results.csv").string();
  std::ifstream f(path, std::ios::binary);
  if (!f) return r;  // nothing finished yet
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // torn: a write cut short
    const std::string line = text.substr(pos, nl - pos);
    const std::string where = path + ":" + std::to_string(++line_no);
    if (line_no == 1) {
      r.schema = ResultsSchema::FromHeader(line, where);
      r.header = line;
      const auto want = r.manifest.find("header");
      if (want != r.manifest.end() && *want != line)
        throw Error("the header is not the one manifest.json names", "", where);
    } else {
      ResultRow row = r.schema->ParseRow(line, where);
      if (cases >= 0 && row.index >= cases)
        throw Error("case index beyond the sweep's " + std::to_string(cases) + " cases",
                    std::to_string(row.index), where);
      const int index = row.index;
      if (!r.rows.emplace(index, std::move(row)).second) r.duplicates.push_back(index);
    }
    pos = nl + 1;
  }
  r.torn_bytes = text.size() - pos;
  if (repair && r.torn_bytes > 0) {
    if (::truncate(path.c_str(), static_cast<off_t>(pos)) != 0) {
      throw Error(std::string("cannot truncate the torn last line: ") + std::strerror(errno), "",
                  path);
    }
  }
  return r;
}

AppendLog::AppendLog(const std::string& path, bool sync) : path_(path), sync_(sync) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw Error(std::string("cannot open for appending: ") + std::strerror(errno), "", path);
}

AppendLog::~AppendLog() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendLog::Append(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string text = line + "\n";
  struct stat st {};
  const off_t before = ::fstat(fd_, &st) == 0 ? st.st_size : -1;
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      // A line cut short would read as torn; take it back so that the file stays whole.
      if (done > 0 && before >= 0) (void)!::ftruncate(fd_, before);
      throw Error(std::string("write failed: ") + std::strerror(err), "", path_);
    }
    done += static_cast<size_t>(n);
  }
  if (sync_ && ::fsync(fd_) != 0)
    throw Error(std::string("fsync failed: ") + std::strerror(errno), "", path_);
}

std::string FormatCaseList(const std::vector<int>& cases, size_t limit) {
  std::string s;
  size_t shown = 0;
  for (size_t i = 0; i < cases.size();) {
    size_t j = i;
    while (j + 1 < cases.size() && cases[j + 1] == cases[j] + 1) ++j;
    if (shown == limit) {
      s += ", ...";
      break;
    }
    if (!s.empty()) s += ", ";
    s += std::to_string(cases[i]);
    if (j > i) {
      s += '-';
      s += std::to_string(cases[j]);
    }
    ++shown;
    i = j + 1;
  }
  return s;
}

}  // namespace daasim::study
