// The closed loop's cost per encounter (issue 15: the parametric tier at >= 1e4 encounters
// per CPU-minute; the image tier's seconds per encounter), on the library's
// correlated-model encounter, with its parts timed apart:
//   BM_LoadEncounterScenario  the scenario read and the encounter sampled and placed
//                             (airspace::ToSimConfig flies both aircraft)
//   BM_FlyUnequipped          the unequipped twin on sim's kinematics
//   BM_ParametricEncounter    a whole parametric-tier encounter (both runs, sensor model,
//                             tracker, alerting, scoring); counter encounters_per_cpu_min
//   BM_ImageEncounter         a whole image-tier encounter (render, detect, track, both runs)
// Baseline in the same run: the unequipped twin, the floor any tier pays.
#include <benchmark/benchmark.h>

#include <string>

#include "daasim/daa/kinematic_run.h"
#include "daasim/pipeline/daa_loop.h"
#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"

namespace daasim::pipeline {
namespace {

scenarios::ScenarioConfig Encounter(int sample, scenarios::DaaSensor sensor) {
  scenarios::ScenarioConfig c = scenarios::LoadScenarioFile(
      std::string(DAASIM_SOURCE_DIR) + "/scenarios/library/encounter_model_daa.yaml");
  c.encounter_model.sample = sample;
  scenarios::ApplyEncounterModel(&c);
  c.daa.sensor = sensor;
  c.output = {false, false, false, false};
  return c;
}

void BM_LoadEncounterScenario(benchmark::State& state) {
  int i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(Encounter(i++ % 50, scenarios::DaaSensor::kParametric));
}
BENCHMARK(BM_LoadEncounterScenario)->Unit(benchmark::kMillisecond);

void BM_FlyUnequipped(benchmark::State& state) {
  const scenarios::ScenarioConfig c = Encounter(6, scenarios::DaaSensor::kParametric);
  for (auto _ : state)
    benchmark::DoNotOptimize(daa::FlyUnequipped(c.sim, SimulationSeed(c), 1 / c.sim.frame_rate_hz));
}
BENCHMARK(BM_FlyUnequipped)->Unit(benchmark::kMillisecond);

void BM_ParametricEncounter(benchmark::State& state) {
  std::vector<scenarios::ScenarioConfig> configs;
  for (int i = 0; i < 50; ++i) configs.push_back(Encounter(i, scenarios::DaaSensor::kParametric));
  RunOptions o;
  o.quiet = true;
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(RunScenario(configs[i++ % configs.size()], o));
  state.counters["encounters_per_cpu_min"] =
      benchmark::Counter(60.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParametricEncounter)->Unit(benchmark::kMillisecond);

void BM_ImageEncounter(benchmark::State& state) {
  const scenarios::ScenarioConfig c = Encounter(6, scenarios::DaaSensor::kImage);
  RunOptions o;
  o.quiet = true;
  for (auto _ : state) benchmark::DoNotOptimize(RunScenario(c, o));
}
BENCHMARK(BM_ImageEncounter)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace daasim::pipeline
