// daasim detect: the paper's detector (CMO, then the HMM filter bank and/or the Viterbi
// filter) on real or synthetic footage, frame by frame.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/app/frame_source.h"
#include "daasim/app/output_dir.h"
#include "daasim/app/synthetic_sequence.h"
#include "daasim/core/error.h"
#include "daasim/core/interrupt.h"
#include "daasim/core/progress.h"
#include "daasim/detector/cmo.h"
#include "daasim/detector/cv_interop.h"
#include "daasim/detector/hmm_bank.h"
#include "daasim/detector/likelihood.h"
#include "daasim/detector/viterbi.h"

namespace daasim::app {
namespace {

// Operational thresholds used when no flag is given. They are starting points for the
// default likelihood table and 8-bit footage; `daasim calibrate` measures proper ones.
constexpr double kDefaultThresholdHmm = 1.0;
constexpr double kDefaultThresholdViterbi = 12.0;

const std::vector<FlagSpec>& DetectFlags() {
  static const std::vector<FlagSpec> flags = {
      {"--algo", "hmm|viterbi|both", "which detector(s) to run (default both)"},
      {"--out", "DIR", "output folder (default out/detect)"},
      {"--force", "", "replace --out even if it holds files daasim did not write"},
      {"--maps", "", "also write 32-bit float TIFF maps per frame (CMO and filter outputs)"},
      {"--threshold-hmm", "X", "declare when the HMM statistic eta > X (default " +
                                   ToText(kDefaultThresholdHmm) + ")"},
      {"--threshold-viterbi", "X", "declare when the Viterbi statistic lambda > X (default " +
                                       ToText(kDefaultThresholdViterbi) + ")"},
      {"--likelihood", "FILE", "HMM likelihood-ratio table (CSV cmo_value,ratio)"},
      {"--synthetic", "", "use the built-in sequence: a dim moving point in noise"},
      {"--frames", "N", "frames of the synthetic sequence (default 150)"},
      {"--seed", "N", "seed of the synthetic sequence (default 1)"},
      {"--threads", "N", "threads per filter (default 1)"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"},
  };
  return flags;
}

struct AlgoStats {
  int declared_frames = 0;
  int first_declared = -1;
  double max_statistic = -1e300;
  int tracked_frames = 0;  // synthetic input only: estimate within 2 px of the truth
  double seconds = 0;
};

bool Within2px(int row, int col, const PixelPos& truth) {
  const double du = col - truth.u, dv = row - truth.v;
  return du * du + dv * dv <= 4.0;
}

}  // namespace

int DetectCommand(const std::vector<std::string>& args) {
  const std::string cmd = "daasim detect";
  const ParsedArgs a = ParseArgs(cmd, args, DetectFlags(), 0, 1);
  if (a.Has("--help")) {
    std::printf("%s", Usage(cmd, "[INPUT]", DetectFlags()).c_str());
    return 0;
  }
  const std::string algo = a.GetString("--algo", "both");
  DAASIM_REQUIRE(algo == "hmm" || algo == "viterbi" || algo == "both", "--algo", algo,
                 "expected hmm, viterbi or both");
  const bool run_hmm = algo != "viterbi", run_viterbi = algo != "hmm";
  const double threshold_hmm = a.GetDouble("--threshold-hmm", kDefaultThresholdHmm, 0, 1e30);
  const double threshold_viterbi =
      a.GetDouble("--threshold-viterbi", kDefaultThresholdViterbi, 0, 1e30);
  const int threads = a.GetInt("--threads", 1, 1, 256);
  const bool synthetic = a.Has("--synthetic");
  DAASIM_REQUIRE(synthetic != (a.positional().size() == 1), cmd,
                 a.positional().empty() ? "" : a.positional()[0],
                 synthetic ? "give either INPUT or --synthetic, not both"
                           : "missing INPUT (a video file or a folder of frames; or --synthetic)");
  DAASIM_REQUIRE(synthetic || (!a.Has("--frames") && !a.Has("--seed")), "--frames/--seed", "",
                 "only apply to --synthetic");

  // Everything that can fail on input is opened before the output folder exists.
  detector::LikelihoodTable table = detector::LikelihoodTable::Default();
  if (auto path = a.Get("--likelihood")) table = detector::LikelihoodTable::Load(*path);
  std::unique_ptr<FrameSource> source;
  SyntheticSequence* synth = nullptr;
  if (synthetic) {
    SyntheticSequenceConfig sc;
    sc.frames = a.GetInt("--frames", sc.frames, 1, 1000000);
    sc.seed = static_cast<uint64_t>(a.GetInt("--seed", 1, 0, 2147483647));
    auto s = std::make_unique<SyntheticSequence>(sc);
    synth = s.get();
    source = std::move(s);
  } else {
    source = OpenFrameSource(a.positional()[0]);
  }
  const bool write_maps = a.Has("--maps");

  detector::CmoConfig cmo_config;
  detector::HmmConfig hmm_config;
  hmm_config.num_threads = threads;
  detector::ViterbiConfig viterbi_config;
  viterbi_config.num_threads = threads;
  std::optional<detector::HmmBank> hmm;
  std::optional<detector::ViterbiFilter> viterbi;
  if (run_hmm) hmm.emplace(hmm_config, table);
  if (run_viterbi) viterbi.emplace(viterbi_config);

  InstallInterruptHandler();
  StagedOutputDir out(a.GetString("--out", "out/detect"), a.Has("--force"));
  std::ofstream csv(out.Path("detections.csv"));
  csv << "frame,algorithm,statistic,row,col,declared\n";
  std::ofstream truth_csv;
  if (synth) {
    truth_csv.open(out.Path("truth.csv"));
    truth_csv << "frame,u_px,v_px\n";
  }

  ProgressBar progress("detect", source->FrameCount(), ProgressBar::ShouldShow(a.Has("--quiet")));
  Image8 frame, y;
  AlgoStats hmm_stats, viterbi_stats;
  int k = 0;
  auto record = [&](const char* name, double stat, int row, int col, double threshold,
                    AlgoStats* s) {
    const bool declared = stat > threshold;
    char line[160];
    std::snprintf(line, sizeof(line), "%d,%s,%.9g,%d,%d,%d\n", k, name, stat, row, col,
                  declared ? 1 : 0);
    csv << line;
    if (declared) {
      ++s->declared_frames;
      if (s->first_declared < 0) s->first_declared = k;
    }
    s->max_statistic = std::max(s->max_statistic, stat);
    if (synth && Within2px(row, col, synth->TargetAt(k))) ++s->tracked_frames;
  };
  using Clock = std::chrono::steady_clock;
  while (source->Next(&frame)) {
    if (Interrupted()) {
      std::fprintf(stderr, "\ndaasim: interrupted; no output written\n");
      return kInterruptedExitCode;
    }
    auto t0 = Clock::now();
    detector::Cmo(frame, &y, cmo_config);
    auto t1 = Clock::now();
    const double cmo_s = std::chrono::duration<double>(t1 - t0).count();
    if (hmm) {
      const detector::HmmOutput& h = hmm->Step(y);
      hmm_stats.seconds += cmo_s + std::chrono::duration<double>(Clock::now() - t1).count();
      record("hmm", h.eta, h.row, h.col, threshold_hmm, &hmm_stats);
    }
    auto t2 = Clock::now();
    if (viterbi) {
      const detector::ViterbiOutput& v = viterbi->Step(y);
      viterbi_stats.seconds += cmo_s + std::chrono::duration<double>(Clock::now() - t2).count();
      record("viterbi", v.statistic, v.row, v.col, threshold_viterbi, &viterbi_stats);
    }
    if (synth) {
      const PixelPos t = synth->TargetAt(k);
      char line[96];
      std::snprintf(line, sizeof(line), "%d,%.4f,%.4f\n", k, t.u, t.v);
      truth_csv << line;
    }
    if (write_maps) {
      WriteFloatMap(out, "cmo", k, detector::AsMat(y));
      if (hmm) {
        for (int f = 0; f < detector::kHmmNumFilters; ++f) {
          WriteFloatMap(out, "hmm" + std::to_string(f), k, detector::AsMat(hmm->posterior(f)));
        }
      }
      if (viterbi) {
        const ImageF dmax = viterbi->dmax();
        WriteFloatMap(out, "viterbi", k, detector::AsMat(dmax));
      }
    }
    ++k;
    progress.Update(k);
  }
  progress.Finish();
  csv.close();
  if (!csv) throw Error("write failed (disk full?)", "", out.Path("detections.csv"));
  if (truth_csv.is_open()) truth_csv.close();
  out.Commit();

  std::printf("daasim detect: %d frames of %dx%d from %s\n", k, frame.width(), frame.height(),
              synthetic ? "the synthetic sequence" : a.positional()[0].c_str());
  std::printf("  %-8s %10s %9s %12s %12s %10s%s\n", "algo", "threshold", "declared",
              "first frame", "max stat", "ms/frame", synth ? "  tracked<=2px" : "");
  auto row = [&](const char* name, double thr, const AlgoStats& s) {
    std::printf("  %-8s %10.4g %9d %12d %12.5g %10.2f", name, thr, s.declared_frames,
                s.first_declared, s.max_statistic, 1e3 * s.seconds / std::max(k, 1));
    if (synth) std::printf("  %11.1f%%", 100.0 * s.tracked_frames / std::max(k, 1));
    std::printf("\n");
  };
  if (hmm) row("hmm", threshold_hmm, hmm_stats);
  if (viterbi) row("viterbi", threshold_viterbi, viterbi_stats);
  std::printf("  outputs: %s/detections.csv%s%s\n", out.final_dir().c_str(),
              synth ? ", truth.csv" : "", write_maps ? ", maps/*.tiff" : "");
  return 0;
}

}  // namespace daasim::app
