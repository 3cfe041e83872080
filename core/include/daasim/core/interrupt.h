#pragma once
// SIGINT/SIGTERM set a flag that long loops poll, so they stop between frames and
// leave no half-written output (StagedOutputDir removes its staging folder).

namespace daasim {
void InstallInterruptHandler();
bool Interrupted();
inline constexpr int kInterruptedExitCode = 130;
}  // namespace daasim
