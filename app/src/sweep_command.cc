// daasim sweep / merge: Monte Carlo and grid sweeps of a base scenario on all cores, over
// MPI ranks or as job-array shards, committed case by case so that nothing is lost.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/pipeline/run.h"
#include "daasim/app/sweep_results.h"
#include "daasim/core/error.h"
#include "daasim/core/files.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/progress.h"
#include "daasim/core/version.h"
#include "daasim/scenarios/sweep.h"

#ifdef DAASIM_WITH_MPI
// The C API only (OpenMPI's mpi.h otherwise pulls in its deprecated C++ bindings).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif
#endif

namespace daasim::app {
namespace fs = std::filesystem;
namespace {

using pipeline::AlgorithmResult;
using pipeline::RunOptions;
using pipeline::RunResult;
using pipeline::RunScenario;

using Clock = std::chrono::steady_clock;

const char* const kAlgoFigures[] = {
    "consistent_detection", "detection_range_m",       "detection_time_s",
    "detection_tti_s",      "detection_delta_dsnr_db", "meets_12_5s_rule",
    "operational_range_m",  "operational_tti_s",       "false_alarms",
    "tracking_fraction",    "mean_tdsnr_db",           "mean_fdsnr_db",
    "mean_delta_dsnr_db",   "frames_in_view"};

std::string ResultsHeader(const scenarios::SweepSpec& spec) {
  std::string h = "case,part,seed,status,error";
  for (const auto& c : spec.columns) {
    h += ',';
    h += CsvCell(c);
  }
  h += ",frames";
  for (const char* algo : {"hmm", "viterbi"}) {
    for (const char* f : kAlgoFigures) {
      h += ',';
      h += algo;
      h += '_';
      h += f;
    }
  }
  return h;
}

std::string Num(double v) { return scenarios::FormatDouble(v); }

void AppendAlgo(std::string* row, const AlgorithmResult& a) {
  const size_t n = std::size(kAlgoFigures);
  if (!a.enabled) {
    row->append(n, ',');
    return;
  }
  const eval::RunSummary& s = a.summary;
  const bool det = s.consistent_detection, op = s.operational_detection_frame >= 0;
  auto cell = [row](const std::string& v) {
    row->push_back(',');
    row->append(v);
  };
  cell(det ? "1" : "0");
  cell(det ? Num(s.detection_range_m) : "");
  cell(det ? Num(s.detection_time_s) : "");
  cell(det ? Num(s.detection_tti_s) : "");
  cell(det ? Num(s.detection_delta_dsnr_db) : "");
  cell(det && s.meets_12_5s_rule ? "1" : "0");
  cell(op ? Num(s.operational_range_m) : "");
  cell(op ? Num(s.operational_tti_s) : "");
  cell(std::to_string(s.false_alarms));
  cell(Num(s.tracking_fraction));
  cell(Num(s.mean_tdsnr_db));
  cell(Num(s.mean_fdsnr_db));
  cell(Num(s.mean_delta_dsnr_db));
  cell(std::to_string(s.frames_in_view));
}

struct CaseOutcome {
  std::string row;  // results.csv line without '\n'; empty: interrupted, not recorded
  int frames = 0;
  double wall_s = 0;
};

struct SweepSettings {
  std::string dir;
  bool detail = false;
  bool pipelined = false;
};

CaseOutcome RunCase(const scenarios::SweepSpec& spec, int index, const SweepSettings& s) {
  const auto t0 = Clock::now();
  const scenarios::SweepCase c = scenarios::ExpandCase(spec, index);
  std::string head = std::to_string(index);
  head += ',';
  head += CsvCell(spec.parts[static_cast<size_t>(c.part)].name);
  head += ',';
  head += std::to_string(c.seed);
  std::string inputs;
  for (const auto& v : c.values) {
    inputs += ',';
    inputs += CsvCell(v);
  }
  CaseOutcome out;
  try {
    scenarios::ScenarioConfig config = scenarios::CaseScenario(spec, c);
    RunOptions options;
    options.quiet = true;
    options.pipelined = s.pipelined;
    config.output = {false, false, false, false};
    if (s.detail) {
      char sub[32];
      std::snprintf(sub, sizeof(sub), "cases/%04d", index);
      options.out_dir = (fs::path(s.dir) / sub).string();
    }
    const RunResult r = RunScenario(config, options);
    out.row = head + ",ok," + inputs + "," + std::to_string(r.frames);
    AppendAlgo(&out.row, r.hmm);
    AppendAlgo(&out.row, r.viterbi);
    out.frames = r.frames;
  } catch (const std::exception& e) {
    if (Interrupted()) return out;
    const bool bad_input = dynamic_cast<const Error*>(&e) != nullptr;
    out.row = head + ",failed," +
              CsvCell(std::string(bad_input ? "" : "internal error: ") + e.what()) + inputs + ",";
    out.row.append(2 * std::size(kAlgoFigures), ',');
  }
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

// results.csv, appended one whole line per write() and fsync'd before the next case is
// reported done.
class ResultsLog {
 public:
  explicit ResultsLog(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error("cannot open for appending", "", path);
  }
  ~ResultsLog() {
    if (fd_ >= 0) ::close(fd_);
  }
  ResultsLog(const ResultsLog&) = delete;
  ResultsLog& operator=(const ResultsLog&) = delete;
  void Append(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string text = line + "\n";
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw Error("write failed (disk full?)", "", path_);
      }
      done += static_cast<size_t>(n);
    }
    if (::fsync(fd_) != 0) throw Error("fsync failed", "", path_);
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::mutex mutex_;
};

void FsyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

struct Shard {
  int k = 1, n = 1;  // 1-based k of n
  bool Owns(int i) const { return i % n == k - 1; }
  std::string Text() const { return n == 1 ? "" : std::to_string(k) + "/" + std::to_string(n); }
};

Shard ParseShard(const std::string& s) {
  Shard sh;
  const size_t slash = s.find('/');
  try {
    size_t a = 0, b = 0;
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    sh.k = std::stoi(s.substr(0, slash), &a);
    sh.n = std::stoi(s.substr(slash + 1), &b);
    if (a != slash || b != s.size() - slash - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw Error("expected K/N with 1 <= K <= N (e.g. 3/8)", s, "--shard");
  }
  if (sh.n < 1 || sh.k < 1 || sh.k > sh.n)
    throw Error("expected K/N with 1 <= K <= N (e.g. 3/8)", s, "--shard");
  return sh;
}

// The output folder, opened for writing: created fresh, or (with --resume) checked to hold
// the same sweep and read for the cases already done.
struct OpenedSweep {
  std::vector<int> pending;
  int done_before = 0;
  std::unique_ptr<ResultsLog> log;
  std::unique_ptr<std::ofstream> timing;
  int lock_fd = -1;
  ~OpenedSweep() {
    if (lock_fd >= 0) ::close(lock_fd);
  }
};

nlohmann::json Manifest(const scenarios::SweepSpec& spec, const Shard& shard) {
  nlohmann::json m;
  m["format"] = "daasim-sweep-1";
  m["name"] = spec.name;
  m["sweep_file"] = fs::absolute(spec.file).lexically_normal().string();
  m["sweep_hash"] = spec.Hash();
  m["cases"] = spec.NumCases();
  m["shard"] = shard.Text();
  m["header"] = ResultsHeader(spec);
  m["software_version"] = Version();
  return m;
}

void OpenSweep(const scenarios::SweepSpec& spec, const std::string& dir, const Shard& shard,
               bool resume, OpenedSweep* o) {
  fs::create_directories(dir);
  o->lock_fd = ::open((fs::path(dir) / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (o->lock_fd < 0 || ::flock(o->lock_fd, LOCK_EX | LOCK_NB) != 0) {
    throw Error("another daasim sweep is writing this folder", "", dir);
  }
  const nlohmann::json want = Manifest(spec, shard);
  const std::string header = ResultsHeader(spec);
  const std::string results = (fs::path(dir) / "results.csv").string();
  std::set<int> done;
  if (fs::exists(fs::path(dir) / "manifest.json")) {
    if (!resume) {
      throw Error(
          "folder already holds a sweep; pass --resume to finish it, or choose another --out", "",
          dir);
    }
    SweepResults r = ReadSweepResults(dir, true);
    for (const char* key : {"sweep_hash", "cases", "shard"}) {
      if (r.manifest.value(key, nlohmann::json()) != want[key]) {
        throw Error(std::string("--resume: the folder holds a different sweep (manifest ") + key +
                        " " + r.manifest.value(key, nlohmann::json()).dump() + ", this sweep " +
                        want[key].dump() + ")",
                    "", dir);
      }
    }
    // Versions may differ in what a figure means (0.2.0: P_T became the target's peak), so
    // one results.csv holds one version's rows.
    if (r.manifest.value("software_version", nlohmann::json()) != want["software_version"]) {
      throw Error("--resume: the sweep was started by daasim " +
                      r.manifest.value("software_version", nlohmann::json()).dump() +
                      " and this is " + want["software_version"].dump() +
                      "; finish it with that version or start it again in a new --out",
                  "", dir);
    }
    if (!r.duplicates.empty()) {
      throw Error("results.csv holds cases twice: " + FormatCaseList(r.duplicates), "", results);
    }
    if (!r.header.empty() && r.header != header)
      throw Error("results.csv has another header", "", results);
    if (r.header.empty()) {
      // Killed before the header reached the disk: start the file again.
      std::ofstream(results, std::ios::trunc).close();
    }
    for (const auto& [i, line] : r.rows) {
      if (!shard.Owns(i))
        throw Error("results.csv holds a case of another shard", std::to_string(i), results);
      done.insert(i);
    }
    o->log = std::make_unique<ResultsLog>(results);
    if (r.header.empty()) o->log->Append(header);
  } else {
    if (fs::exists(results)) {
      // Killed between the header and the manifest: only a header (or nothing) to lose.
      std::ifstream in(results);
      std::string line;
      int lines = 0;
      while (std::getline(in, line)) ++lines;
      if (lines > 1) throw Error("folder has results.csv but no manifest.json", "", dir);
    }
    std::ofstream(results, std::ios::trunc).close();
    o->log = std::make_unique<ResultsLog>(results);
    o->log->Append(header);
    std::ifstream in(spec.file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    WriteFileAtomically((fs::path(dir) / "sweep.yaml").string(), text.str());
    WriteFileAtomically((fs::path(dir) / "manifest.json").string(), want.dump(2) + "\n");
    FsyncDir(dir);
  }
  const std::string timing_path = (fs::path(dir) / "timing.csv").string();
  const bool new_timing = !fs::exists(timing_path);
  o->timing = std::make_unique<std::ofstream>(timing_path, std::ios::app);
  if (new_timing) *o->timing << "case,rank,worker,frames,wall_s\n";
  for (int i = 0; i < spec.NumCases(); ++i) {
    if (shard.Owns(i) && !done.count(i)) o->pending.push_back(i);
  }
  o->done_before = static_cast<int>(done.size());
}

// The local part of a run: `workers` threads taking case indices from `next` and reporting
// each outcome to `commit` (thread-safe). Stops taking cases when interrupted.
class CaseQueue {
 public:
  explicit CaseQueue(std::vector<int> pending) : pending_(std::move(pending)) {}
  std::optional<int> Next() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (Interrupted() || next_ >= pending_.size()) return std::nullopt;
    return pending_[next_++];
  }
  size_t size() const { return pending_.size(); }

 private:
  std::vector<int> pending_;
  size_t next_ = 0;
  std::mutex mutex_;
};

struct Tally {
  std::mutex mutex;
  int done = 0, ok = 0, failed = 0;
  int abandoned = 0;  // cases an interrupted MPI rank gave back unrun
  long frames = 0;
  double case_s = 0;
};

void Record(const CaseOutcome& o, int index, int rank, int worker, OpenedSweep* sweep, Tally* tally,
            ProgressBar* progress) {
  if (o.row.empty()) return;
  sweep->log->Append(o.row);
  std::lock_guard<std::mutex> lock(tally->mutex);
  *sweep->timing << index << "," << rank << "," << worker << "," << o.frames << "," << o.wall_s
                 << "\n";
  sweep->timing->flush();
  ++tally->done;
  (o.row.find(",ok,") != std::string::npos ? tally->ok : tally->failed)++;
  tally->frames += o.frames;
  tally->case_s += o.wall_s;
  progress->Update(tally->done);
}

std::vector<std::thread> StartWorkers(int workers, int rank, const scenarios::SweepSpec& spec,
                                      const SweepSettings& settings, CaseQueue* queue,
                                      OpenedSweep* sweep, Tally* tally, ProgressBar* progress,
                                      std::exception_ptr* error, std::mutex* error_mutex) {
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w) {
    threads.emplace_back([=, &spec, &settings]() {
      try {
        while (auto i = queue->Next())
          Record(RunCase(spec, *i, settings), *i, rank, w, sweep, tally, progress);
      } catch (...) {
        std::lock_guard<std::mutex> lock(*error_mutex);
        if (!*error) *error = std::current_exception();
      }
    });
  }
  return threads;
}

#ifdef DAASIM_WITH_MPI
// MPI is used only when the process was started by an MPI launcher (mpirun/srun), so a
// plain `daasim sweep` never pays for, or depends on, MPI's start-up.
bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

// Open MPI never frees what its start-up allocates (MCA variable registry, PMIx,
// plugins), MPI_Finalize included; under AddressSanitizer those allocations are kept out
// of LeakSanitizer's report, which still covers everything daasim allocates. (A
// suppression file cannot do it: the plugins' frames have no module names.)
class LsanIgnoreScope {
 public:
  LsanIgnoreScope() {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_disable();
#endif
  }
  ~LsanIgnoreScope() {
#if defined(__SANITIZE_ADDRESS__)
    __lsan_enable();
#endif
  }
  LsanIgnoreScope(const LsanIgnoreScope&) = delete;
  LsanIgnoreScope& operator=(const LsanIgnoreScope&) = delete;
};

class MpiSession {
 public:
  MpiSession() {
    if (!LaunchedByMpi()) return;
    int provided = 0;
    LsanIgnoreScope ignore;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    active_ = true;
  }
  ~MpiSession() {
    LsanIgnoreScope ignore;
    if (active_) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

constexpr int kTagRequest =
    1;                       // worker -> root: give me a case (payload: a finished row or nothing)
constexpr int kTagWork = 2;  // root -> worker: a case index, or -1: stop

// Rank > 0: asks rank 0 for cases one at a time and sends back each result line.
void MpiWorker(const scenarios::SweepSpec& spec, const SweepSettings& settings, int rank) {
  std::string payload;  // "" first; then "row\ncase,rank,worker,frames,wall_s"
  for (;;) {
    MPI_Send(payload.data(), static_cast<int>(payload.size()), MPI_CHAR, 0, kTagRequest,
             MPI_COMM_WORLD);
    int index = -1;
    MPI_Recv(&index, 1, MPI_INT, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return;
    const CaseOutcome o = Interrupted() ? CaseOutcome{} : RunCase(spec, index, settings);
    if (o.row.empty()) {
      // Interrupted: tell rank 0 that this case was not run, and stop.
      const char quit = '!';
      MPI_Send(&quit, 1, MPI_CHAR, 0, kTagRequest, MPI_COMM_WORLD);
      return;
    }
    payload.clear();
    if (!o.row.empty()) {
      char timing[128];
      std::snprintf(timing, sizeof(timing), "%d,%d,0,%d,%g", index, rank, o.frames, o.wall_s);
      payload = o.row + "\n" + timing;
    }
  }
}

// Rank 0: hands out case indices on request (dynamic scheduling), commits the rows the
// workers send back, and runs `local_workers` threads of its own.
void MpiRoot(int size, CaseQueue* queue, OpenedSweep* sweep, Tally* tally, ProgressBar* progress) {
  int stopped = 0;
  std::vector<char> buf;
  while (stopped < size - 1) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    buf.resize(static_cast<size_t>(count) + 1);
    MPI_Recv(buf.data(), count, MPI_CHAR, st.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    const std::string payload(buf.data(), static_cast<size_t>(count));
    if (payload == "!") {  // that rank was interrupted and stopped without its case
      ++stopped;
      ++tally->abandoned;
      continue;
    }
    if (!payload.empty()) {
      const size_t nl = payload.find('\n');
      sweep->log->Append(payload.substr(0, nl));
      const std::string timing = payload.substr(nl + 1);
      const auto cells = SplitCsvLine(timing);
      std::lock_guard<std::mutex> lock(tally->mutex);
      *sweep->timing << timing << "\n";
      sweep->timing->flush();
      ++tally->done;
      (payload.find(",ok,") < nl ? tally->ok : tally->failed)++;
      if (cells.size() == 5) {
        tally->frames += std::stol(cells[3]);
        tally->case_s += std::stod(cells[4]);
      }
      progress->Update(tally->done);
    }
    const std::optional<int> next = queue->Next();
    int index = next ? *next : -1;
    MPI_Send(&index, 1, MPI_INT, st.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (index < 0) ++stopped;
  }
}
#endif

const std::vector<FlagSpec>& SweepFlags() {
  static const std::vector<FlagSpec> flags = {
      {"--out", "DIR", "output folder (default out/<sweep name>)"},
      {"--workers", "N", "cases run at once (default: all cores; under MPI: 1 per rank)"},
      {"--resume", "", "finish the sweep in --out: skip the cases already in results.csv"},
      {"--shard", "K/N", "run only cases i with i % N == K-1 (K is 1-based; job arrays)"},
      {"--case", "I", "with --emit-scenario: the case to print"},
      {"--emit-scenario", "", "print case I's scenario file (rerun it with daasim run)"},
      {"--list", "", "print the number of cases and each case's seed and values, then exit"},
      {"--detail", "", "write each case's run outputs under DIR/cases/NNNN/"},
      {"--pipelined", "", "run each case's render and detector stages on two threads"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"},
  };
  return flags;
}

}  // namespace

int SweepCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim sweep";
  const ParsedArgs a = ParseArgs(cmd, args, SweepFlags(), 0, 1);
  if (a.Has("--help") || a.positional().empty()) {
    std::printf("%s", Usage(cmd, "SWEEP.yaml", SweepFlags()).c_str());
    std::printf(
        "Sweep files: docs/scaling.md and scenarios/studies/; results.csv: one line per case.\n");
    return a.Has("--help") ? 0 : 2;
  }
  const scenarios::SweepSpec spec = scenarios::LoadSweepFile(a.positional()[0]);
  const int n = spec.NumCases();
  if (a.Has("--emit-scenario") || a.Has("--case")) {
    if (!a.Has("--emit-scenario") || !a.Has("--case")) {
      throw Error("--case and --emit-scenario go together", "", "daasim sweep");
    }
    const int i = a.GetInt("--case", 0, 0, n - 1);
    std::printf("%s", scenarios::EmitCaseScenario(spec, scenarios::ExpandCase(spec, i)).c_str());
    return 0;
  }
  if (a.Has("--list")) {
    std::printf("%s: %d cases\ncase,part,seed", spec.name.c_str(), n);
    for (const auto& c : spec.columns) std::printf(",%s", CsvCell(c).c_str());
    std::printf("\n");
    for (int i = 0; i < n; ++i) {
      const auto c = scenarios::ExpandCase(spec, i);
      std::printf("%d,%s,%llu", i, spec.parts[static_cast<size_t>(c.part)].name.c_str(),
                  static_cast<unsigned long long>(c.seed));
      for (const auto& v : c.values) std::printf(",%s", CsvCell(v).c_str());
      std::printf("\n");
    }
    return 0;
  }
  const Shard shard = a.Has("--shard") ? ParseShard(*a.Get("--shard")) : Shard{};
  SweepSettings settings;
  settings.dir = a.GetString("--out", "out/" + spec.name);
  settings.detail = a.Has("--detail");
  settings.pipelined = a.Has("--pipelined");
  InstallInterruptHandler();

  int rank = 0, size = 1;
#ifdef DAASIM_WITH_MPI
  MpiSession mpi;
  rank = mpi.rank();
  size = mpi.size();
#endif
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int workers = a.GetInt("--workers", size > 1 ? 1 : cores, 1, 4096);

  OpenedSweep sweep;
#ifdef DAASIM_WITH_MPI
  if (size > 1) {
    // Rank 0 opens the folder; the others wait to hear whether that worked.
    int ok = 1;
    std::optional<Error> open_error;
    if (rank == 0) {
      try {
        OpenSweep(spec, settings.dir, shard, a.Has("--resume"), &sweep);
      } catch (const Error& e) {
        ok = 0;
        open_error = e;
      }
    }
    MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
    if (open_error) throw *open_error;
    if (!ok) return 2;  // rank 0 prints the error
    if (rank > 0) {
      MpiWorker(spec, settings, rank);
      return Interrupted() ? kInterruptedExitCode : 0;
    }
  }
#endif
  if (size == 1) OpenSweep(spec, settings.dir, shard, a.Has("--resume"), &sweep);
  const int todo = static_cast<int>(sweep.pending.size());
  const bool quiet = a.Has("--quiet");
  if (!quiet) {
    const int total_workers = workers + (size - 1);  // ranks > 0 run one case at a time
    const std::string shard_text = shard.n > 1 ? " (shard " + shard.Text() + ")" : "";
    const std::string ranks_text = size > 1 ? " over " + std::to_string(size) + " MPI ranks" : "";
    std::fprintf(stderr,
                 "daasim sweep %s: %d cases%s, %d done before, %d to run on %d worker%s%s\n",
                 spec.name.c_str(), n, shard_text.c_str(), sweep.done_before, todo, total_workers,
                 total_workers == 1 ? "" : "s", ranks_text.c_str());
  }
  const auto t0 = Clock::now();
  CaseQueue queue(sweep.pending);
  Tally tally;
  ProgressBar progress("sweep " + spec.name, todo, ProgressBar::ShouldShow(quiet));
  std::exception_ptr error;
  std::mutex error_mutex;
  std::vector<std::thread> threads = StartWorkers(workers, rank, spec, settings, &queue, &sweep,
                                                  &tally, &progress, &error, &error_mutex);
#ifdef DAASIM_WITH_MPI
  if (size > 1) {
    try {
      MpiRoot(size, &queue, &sweep, &tally, &progress);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "daasim: error: %s\n", e.what());
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
  }
#endif
  for (auto& t : threads) t.join();
  progress.Finish();
  if (error) std::rethrow_exception(error);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  const std::string results = (fs::path(settings.dir) / "results.csv").string();
  if (Interrupted() || tally.abandoned > 0) {
    std::fprintf(stderr,
                 "daasim sweep: interrupted after %d of %d cases; finish with --resume --out %s\n",
                 tally.done, todo, settings.dir.c_str());
    return kInterruptedExitCode;
  }
  std::printf("daasim sweep %s: %d cases run (%d ok, %d failed) in %.1f s", spec.name.c_str(),
              tally.done, tally.ok, tally.failed, wall_s);
  if (tally.done > 0 && wall_s > 0) {
    std::printf(", %.0f cases/h, %.1f frames/s (%.1f per worker)", 3600.0 * tally.done / wall_s,
                tally.frames / wall_s, tally.case_s > 0 ? tally.frames / tally.case_s : 0.0);
  }
  std::printf("\n  results: %s\n", results.c_str());
  return 0;
}

int MergeCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim merge";
  const std::vector<FlagSpec> flags = {{"--out", "DIR", "the merged sweep folder (required)"},
                                       {"--help", "", "show this help"}};
  const ParsedArgs a = ParseArgs(cmd, args, flags, 0, 1000000);
  if (a.Has("--help") || a.positional().empty()) {
    std::printf("%s", Usage(cmd, "SHARD_DIR...", flags).c_str());
    return a.Has("--help") ? 0 : 2;
  }
  const auto out = a.Get("--out");
  if (!out) throw Error("--out DIR is required", "", cmd);
  std::vector<SweepResults> parts;
  for (const auto& dir : a.positional()) parts.push_back(ReadSweepResults(dir, false));
  const nlohmann::json& m0 = parts[0].manifest;
  std::map<int, std::string> rows;
  std::vector<int> twice;
  for (size_t p = 0; p < parts.size(); ++p) {
    const auto& dir = a.positional()[p];
    for (const char* key : {"sweep_hash", "cases", "header", "software_version"}) {
      if (parts[p].manifest.value(key, nlohmann::json()) != m0.value(key, nlohmann::json())) {
        throw Error(std::string("shard folders are of different sweeps (manifest ") + key +
                        " differs from " + a.positional()[0] + ")",
                    "", dir);
      }
    }
    for (int d : parts[p].duplicates) twice.push_back(d);
    for (const auto& [i, line] : parts[p].rows) {
      if (!rows.emplace(i, line).second) twice.push_back(i);
    }
  }
  const int cases = m0.value("cases", 0);
  std::vector<int> missing;
  for (int i = 0; i < cases; ++i) {
    if (!rows.count(i)) missing.push_back(i);
  }
  std::sort(twice.begin(), twice.end());
  twice.erase(std::unique(twice.begin(), twice.end()), twice.end());
  if (!twice.empty()) {
    throw Error("cases present more than once: " + FormatCaseList(twice),
                std::to_string(twice.size()) + " cases", cmd);
  }
  if (!missing.empty()) {
    throw Error("cases missing (run their shards, or finish them with --resume): " +
                    FormatCaseList(missing),
                std::to_string(missing.size()) + " of " + std::to_string(cases), cmd);
  }
  fs::create_directories(*out);
  if (fs::exists(fs::path(*out) / "manifest.json"))
    throw Error("folder already holds a sweep", "", *out);
  std::string text = parts[0].header + "\n";
  for (const auto& [i, line] : rows) text += line + "\n";
  WriteFileAtomically((fs::path(*out) / "results.csv").string(), text);
  std::string timing = "case,rank,worker,frames,wall_s\n";
  for (const auto& dir : a.positional()) {
    std::ifstream f(fs::path(dir) / "timing.csv");
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) timing += line + "\n";
  }
  WriteFileAtomically((fs::path(*out) / "timing.csv").string(), timing);
  {
    std::ifstream f(fs::path(a.positional()[0]) / "sweep.yaml", std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    WriteFileAtomically((fs::path(*out) / "sweep.yaml").string(), s.str());
  }
  nlohmann::json m = m0;
  m["shard"] = "";
  m["merged_from"] = a.positional();
  WriteFileAtomically((fs::path(*out) / "manifest.json").string(), m.dump(2) + "\n");
  std::printf("daasim merge: %d cases from %zu folders -> %s/results.csv\n", cases, parts.size(),
              out->c_str());
  return 0;
}

}  // namespace daasim::app
