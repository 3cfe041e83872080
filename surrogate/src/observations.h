#pragma once
// Checks shared by the fit and the validation (not public API).

#include <span>
#include <vector>

#include "daasim/surrogate/sensor_model.h"

namespace daasim::surrogate {

// Throws daasim::Error naming "observations[i].<field>" for the first bad row; `runs` is
// GroupRuns(obs) (a repeated time inside a run is an error).
void CheckObservations(std::span<const FrameObservation> obs,
                       const std::vector<std::vector<size_t>>& runs);

}  // namespace daasim::surrogate
