# The plotting script is embedded in the binary as a string.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plots/run_plots.py DAASIM_RUN_PLOTS_PY)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/run_plots_script.h.tmp
  "#pragma once\ninline constexpr const char kRunPlotsScript[] = R\"DAASIM_PY(${DAASIM_RUN_PLOTS_PY})DAASIM_PY\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/run_plots_script.h.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/run_plots_script.h COPYONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plots/run_plots.py)

daasim_add_module(app
  SOURCES src/cli.cc src/frame_source.cc src/synthetic_sequence.cc src/output_dir.cc
          src/progress.cc src/interrupt.cc src/plots.cc src/engagement_view.cc src/frame_maker.cc src/run.cc
          src/detect_command.cc src/run_command.cc src/train_command.cc
          src/sweep_command.cc src/report_command.cc
          src/export_command.cc src/score_command.cc
  DEPS daasim::core daasim::detector daasim::sim daasim::render daasim::eval
       daasim::scenarios ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(daasim_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(daasim src/main.cc)
target_link_libraries(daasim PRIVATE daasim::app daasim_options)
# Sweeps: the results folder (shared by sweep, merge and report) and MPI when found.
target_sources(daasim_app PRIVATE src/sweep_results.cc)
if(DAASIM_WITH_MPI AND MPI_C_FOUND)
  target_link_libraries(daasim_app PRIVATE MPI::MPI_C)
  target_compile_definitions(daasim_app PRIVATE DAASIM_WITH_MPI)
endif()
# daasim report's plotting script, embedded like run_plots.py.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/plots/report_plots.py DAASIM_REPORT_PLOTS_PY)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/report_plots_script.h.tmp
  "#pragma once\ninline constexpr const char kReportPlotsScript[] = R\"DAASIM_PY(${DAASIM_REPORT_PLOTS_PY})DAASIM_PY\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/report_plots_script.h.tmp
               ${CMAKE_CURRENT_BINARY_DIR}/generated/report_plots_script.h COPYONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS plots/report_plots.py)
