#pragma once
namespace daasim {
// The software version written into every output (summary.json, CSV headers).
const char* Version();
}  // namespace daasim
