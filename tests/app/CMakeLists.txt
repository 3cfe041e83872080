daasim_add_test(app_test
  SOURCES cli_test.cc frame_source_test.cc output_dir_test.cc
  DEPS daasim::app)
# End-to-end: runs the daasim binary itself.
daasim_add_test(detect_command_test
  SOURCES detect_command_test.cc
  DEPS daasim::app)
add_dependencies(detect_command_test daasim)
target_compile_definitions(detect_command_test PRIVATE DAASIM_EXE="$<TARGET_FILE:daasim>")
daasim_add_test(run_command_test
  SOURCES run_command_test.cc
  DEPS daasim::app nlohmann_json::nlohmann_json
  LABELS e2e)
add_dependencies(run_command_test daasim)
target_compile_definitions(run_command_test PRIVATE DAASIM_EXE="$<TARGET_FILE:daasim>")
daasim_add_test(export_score_test
  SOURCES export_score_test.cc
  DEPS daasim::app nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  LABELS e2e)
add_dependencies(export_score_test daasim)
target_compile_definitions(export_score_test PRIVATE DAASIM_EXE="$<TARGET_FILE:daasim>")
daasim_add_test(sweep_command_test
  SOURCES sweep_command_test.cc
  DEPS daasim::app nlohmann_json::nlohmann_json
  LABELS e2e)
add_dependencies(sweep_command_test daasim)
target_compile_definitions(sweep_command_test PRIVATE DAASIM_EXE="$<TARGET_FILE:daasim>")
if(DAASIM_WITH_MPI AND MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(sweep_command_test PRIVATE DAASIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
