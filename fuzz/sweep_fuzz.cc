// libFuzzer target: sweep YAML through scenarios::LoadSweepString, then the first and last
// case of every part expanded and turned into the scenario file `daasim sweep` writes for
// it, which must load.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "daasim/scenarios/sweep.h"
#include "fuzz_util.h"

namespace {
// Relative base paths in the seeds (scenarios/studies/*.yaml) resolve as they do there.
const std::string kSourceDir = std::string(DAASIM_SOURCE_DIR) + "/scenarios/studies";
constexpr size_t kMaxPartsExpanded = 4;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace daasim;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<scenarios::SweepSpec> spec;
  if (!fuzz::LoadsOrRejects([&] {
        spec = scenarios::LoadSweepString(text, "fuzz_sweep.yaml", kSourceDir);
        spec->Hash();
      }))
    return 0;
  std::vector<int> cases;
  for (size_t p = 0; p < std::min(spec->parts.size(), kMaxPartsExpanded); ++p) {
    const scenarios::SweepPart& part = spec->parts[p];
    cases.push_back(part.first_case);
    cases.push_back(part.first_case + part.NumCases() - 1);
  }
  for (const int i : cases) {
    scenarios::SweepCase c;
    fuzz::MustSucceed("ExpandCase", [&] { c = scenarios::ExpandCase(*spec, i); });
    if (c.values.size() != spec->columns.size())
      fuzz::Finding("case " + std::to_string(i) + " has " + std::to_string(c.values.size()) +
                    " values for " + std::to_string(spec->columns.size()) + " columns");
    // A case's values may still break a cross-key rule of the scenario (a clean error).
    std::string emitted;
    if (!fuzz::LoadsOrRejects([&] { emitted = scenarios::EmitCaseScenario(*spec, c); })) continue;
    fuzz::MustSucceed("loading EmitCaseScenario's output",
                      [&] { scenarios::LoadScenarioString(emitted, "case.yaml", kSourceDir); });
  }
  return 0;
}
