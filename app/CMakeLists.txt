daasim_embed_script(plots/report_plots.py kReportPlotsScript report_plots_script.h)

daasim_add_module(app
  SOURCES src/cli.cc
          src/detect_command.cc src/run_command.cc src/train_command.cc
          src/sweep_command.cc src/report_command.cc src/fit_sensor_command.cc
          src/export_command.cc src/score_command.cc
  DEPS daasim::study daasim::pipeline daasim::core daasim::detector daasim::sim daasim::render daasim::eval
       daasim::scenarios daasim::media opencv_core nlohmann_json::nlohmann_json)
target_include_directories(daasim_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(daasim src/main.cc)
target_link_libraries(daasim PRIVATE daasim::app daasim_options)
