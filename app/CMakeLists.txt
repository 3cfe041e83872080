# Plotting scripts are embedded in the binary as strings, so daasim finds them anywhere.
function(daasim_embed_script script symbol header)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${script} text)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/${header}.tmp
    "#pragma once\ninline constexpr const char ${symbol}[] = R\"DAASIM_PY(${text})DAASIM_PY\";\n")
  configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/${header}.tmp
                 ${CMAKE_CURRENT_BINARY_DIR}/generated/${header} COPYONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${script})
endfunction()
daasim_embed_script(plots/run_plots.py kRunPlotsScript run_plots_script.h)
daasim_embed_script(plots/report_plots.py kReportPlotsScript report_plots_script.h)

daasim_add_module(app
  SOURCES src/cli.cc src/frame_source.cc src/synthetic_sequence.cc src/output_dir.cc
          src/progress.cc src/interrupt.cc src/plots.cc src/engagement_view.cc src/frame_maker.cc src/run.cc
          src/detect_command.cc src/run_command.cc src/train_command.cc
          src/export_command.cc src/score_command.cc
  DEPS daasim::core daasim::detector daasim::sim daasim::render daasim::eval
       daasim::scenarios ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(daasim_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The sweep and report commands are thin lines over daasim::study (which uses daasim::app
# to run a case), so they are compiled into the program rather than into daasim_app.
add_executable(daasim src/main.cc src/sweep_command.cc src/report_command.cc)
target_link_libraries(daasim PRIVATE daasim::app daasim::study daasim_options)
target_include_directories(daasim PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
