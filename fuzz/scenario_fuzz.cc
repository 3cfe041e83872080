// libFuzzer target: scenario YAML through scenarios::LoadScenarioString (which validates),
// then the promise of EmitScenario: an accepted file emits a complete file that loads back
// to the same config (compared by emitting it again).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "daasim/scenarios/scenario.h"
#include "fuzz_util.h"

namespace {
// Relative paths in the seeds (scenarios/library/*.yaml) resolve as they do there.
const std::string kSourceDir = std::string(DAASIM_SOURCE_DIR) + "/scenarios/library";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace daasim;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<scenarios::ScenarioConfig> config;
  if (!fuzz::LoadsOrRejects([&] {
        config = scenarios::LoadScenarioString(text, "fuzz.yaml", kSourceDir);
        config->Validate();
      }))
    return 0;
  std::string emitted, again;
  fuzz::MustSucceed("EmitScenario", [&] { emitted = scenarios::EmitScenario(*config); });
  fuzz::MustSucceed("reloading EmitScenario's output", [&] {
    again = scenarios::EmitScenario(
        scenarios::LoadScenarioString(emitted, "emitted.yaml", config->source_dir));
  });
  if (again != emitted)
    fuzz::Finding("EmitScenario's output does not load back to the same config:\n--- emitted\n" +
                  emitted + "--- reloaded and emitted\n" + again);
  return 0;
}
