#pragma once
// The closed loop's fast tier: the engagement flown on sim's kinematics alone, each
// frame's declarations drawn from a sensor model fitted on image-in-the-loop runs
// (surrogate/), then the same alerting chain and manoeuvre as the image tier. No frame is
// rendered: thousands of encounters a minute for a risk-ratio study (docs/daa.md).

#include <string>

#include "daasim/pipeline/run.h"
#include "daasim/scenarios/scenario.h"
#include "daasim/sim/truth.h"
#include "daasim/surrogate/sensor_model.h"

namespace daasim::pipeline {

// What the sensor model conditions on in one frame, from the truth alone. The tiers must
// agree on it: the fit's training rows use it too (`daasim fit-sensor`).
surrogate::FrameFeatures SensorFeatures(const sim::FrameTruth& truth);

// daa.sensor_model_file resolved against the scenario's folder, or the shipped fit.
std::string SensorModelPath(const scenarios::ScenarioConfig& config);
// The parsed model of that file, read once per process (a study reads it per case).
const surrogate::SensorModel& LoadSensorModel(const scenarios::ScenarioConfig& config);

// One encounter flown equipped (sensor model → tracker → alert → manoeuvre) and
// unequipped; RunResult::daa holds the paired outcome, frames the frames flown. With
// options.out_dir, summary.json is written there (staged like a run's outputs).
RunResult RunParametric(const scenarios::ScenarioConfig& config, const RunOptions& options);

}  // namespace daasim::pipeline
