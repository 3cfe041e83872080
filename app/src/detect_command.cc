// daasim detect: the paper's detector (CMO, then the HMM filter bank and/or the Viterbi
// filter) on real or synthetic footage, frame by frame (pipeline/detect.h).

#include <cstdio>
#include <memory>
#include <thread>

#include "daasim/app/cli.h"
#include "daasim/app/commands.h"
#include "daasim/core/error.h"
#include "daasim/core/interrupt.h"
#include "daasim/detector/likelihood.h"
#include "daasim/pipeline/detect.h"
#include "daasim/pipeline/frame_source.h"
#include "daasim/pipeline/synthetic_sequence.h"
#include "daasim/stabilize/stabilizer.h"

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
      {"--threshold-hmm", "X",
       "declare when the HMM statistic eta > X (default " + ToText(kDefaultThresholdHmm) + ")"},
      {"--threshold-viterbi", "X",
       "declare when the Viterbi statistic lambda > X (default " +
           ToText(kDefaultThresholdViterbi) + ")"},
      {"--likelihood", "FILE", "HMM likelihood-ratio table (CSV cmo_value,ratio)"},
      {"--stabilize", "none|image|phase",
       "compensate camera motion before CMO (default none); estimates go to motion.csv"},
      {"--synthetic", "", "use the built-in sequence: a dim moving point in noise"},
      {"--frames", "N", "frames of the synthetic sequence (default 150)"},
      {"--seed", "N", "seed of the synthetic sequence (default 1)"},
      {"--threads", "N", "threads per filter (default 1)"},
      {"--serial", "", "one thread: no decoding ahead, filters one after the other"},
      {"--profile", "", "print the per-stage time breakdown"},
      {"--quiet", "", "no progress bar"},
      {"--help", "", "show this help"},
  };
  return flags;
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
  pipeline::DetectOptions options;
  pipeline::DetectorSetConfig& dc = options.detectors;
  dc.hmm = algo != "viterbi";
  dc.viterbi = algo != "hmm";
  dc.hmm_threshold = a.GetDouble("--threshold-hmm", kDefaultThresholdHmm, 0, 1e30);
  dc.viterbi_threshold = a.GetDouble("--threshold-viterbi", kDefaultThresholdViterbi, 0, 1e30);
  dc.threads_per_detector = a.GetInt("--threads", 1, 1, 256);
  const bool serial = a.Has("--serial");
  // Two filters side by side and decoding ahead pay only with a core for each.
  const bool spare_core = std::thread::hardware_concurrency() >= 2;
  dc.concurrent = !serial && spare_core;
  options.overlap_decode = !serial && spare_core;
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
  std::unique_ptr<pipeline::FrameSource> source;
  const pipeline::SyntheticSequence* synth = nullptr;
  if (synthetic) {
    pipeline::SyntheticSequenceConfig sc;
    sc.frames = a.GetInt("--frames", sc.frames, 1, 1000000);
    sc.seed = static_cast<uint64_t>(a.GetInt("--seed", 1, 0, 2147483647));
    auto s = std::make_unique<pipeline::SyntheticSequence>(sc);
    synth = s.get();
    source = std::move(s);
  } else {
    source = pipeline::OpenFrameSource(a.positional()[0]);
  }
  options.stabilization.method =
      stabilize::ParseMethod(a.GetString("--stabilize", "none"), "--stabilize");
  options.write_maps = a.Has("--maps");
  options.quiet = a.Has("--quiet");
  options.out_dir = a.GetString("--out", "out/detect");
  options.force = a.Has("--force");

  const pipeline::DetectResult r = pipeline::DetectFootage(source.get(), synth, table, options);
  if (r.interrupted) {
    std::fprintf(stderr, "\ndaasim: interrupted; no output written\n");
    return kInterruptedExitCode;
  }
  const int n = std::max(r.frames, 1);
  std::printf("daasim detect: %d frames of %dx%d from %s\n", r.frames, r.width, r.height,
              synthetic ? "the synthetic sequence" : a.positional()[0].c_str());
  std::printf("  %-8s %10s %9s %12s %12s %10s%s\n", "algo", "threshold", "declared", "first frame",
              "max stat", "ms/frame", synth ? "  tracked<=2px" : "");
  for (const auto& s : r.algorithms) {
    // A filter's cost per frame includes the CMO it reads.
    std::printf("  %-8s %10.4g %9d %12d %12.5g %10.2f", s.name.c_str(), s.threshold,
                s.declared_frames, s.first_declared, s.max_statistic,
                1e3 * (r.profile.cmo_s + s.filter_s) / n);
    if (synth) std::printf("  %11.1f%%", 100.0 * s.tracked_frames / n);
    std::printf("\n");
  }
  std::printf("  outputs: %s/detections.csv%s%s%s\n", r.out_dir.c_str(), synth ? ", truth.csv" : "",
              options.stabilization.method != stabilize::Method::kNone ? ", motion.csv" : "",
              options.write_maps ? ", maps/*.tiff" : "");
  if (options.stabilization.method != stabilize::Method::kNone) {
    std::printf("  stabilize %s: no motion estimate on %d of %d frames\n",
                stabilize::MethodName(options.stabilization.method),
                r.frames_without_motion_estimate, std::max(r.frames - 1, 0));
  }
  if (a.Has("--profile")) {
    const pipeline::DetectProfile& p = r.profile;
    std::printf(
        "profile (%d frames, ms/frame): decode %.3f | stabilize %.3f | cmo %.3f || filters "
        "%.3f | write %.3f\n"
        "  stage 1 (decode+stabilize+cmo) %.3f ms, stage 2 (filters+write) %.3f ms%s; wall "
        "%.3f ms/frame = %.1f frames/s\n",
        r.frames, 1e3 * p.decode_s / n, 1e3 * p.stabilize_s / n, 1e3 * p.cmo_s / n,
        1e3 * p.filters_s / n, 1e3 * p.write_s / n,
        1e3 * (p.decode_s + p.stabilize_s + p.cmo_s) / n, 1e3 * (p.filters_s + p.write_s) / n,
        options.overlap_decode ? " (overlapped)" : "", 1e3 * p.wall_s / n,
        n / std::max(p.wall_s, 1e-9));
  }
  return 0;
}

}  // namespace daasim::app
