#pragma once
// One function per `daasim` subcommand. Each takes the arguments after the subcommand,
// returns the process exit code, and throws daasim::Error for bad input (main turns it
// into one line on stderr and exit code 2).

#include <string>
#include <vector>

namespace daasim::app {

int DetectCommand(const std::vector<std::string>& args);
int RunCommand(const std::vector<std::string>& args);
int SchemaCommand(const std::vector<std::string>& args);
int RenderCommand(const std::vector<std::string>& args);
int TrainCommand(const std::vector<std::string>& args);
int CalibrateCommand(const std::vector<std::string>& args);
// Monte Carlo and studies (app/src/sweep_command.cc, report_command.cc).
int SweepCommand(const std::vector<std::string>& args);
int MergeCommand(const std::vector<std::string>& args);
int ReportCommand(const std::vector<std::string>& args);
// Ground truth for other people's CI (app/src/export_command.cc, score_command.cc).
int ExportCommand(const std::vector<std::string>& args);
int ScoreCommand(const std::vector<std::string>& args);
// The parametric tier's sensor model from image-in-the-loop runs (fit_sensor_command.cc).
int FitSensorCommand(const std::vector<std::string>& args);

}  // namespace daasim::app
