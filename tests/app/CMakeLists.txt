daasim_add_test(app_test
  SOURCES cli_test.cc
  DEPS daasim::app)

# End-to-end tests run the daasim binary itself (DAASIM_EXE).
function(daasim_add_binary_test name)
  daasim_add_test(${name} SOURCES ${name}.cc ${ARGN})
  add_dependencies(${name} daasim)
  target_compile_definitions(${name} PRIVATE DAASIM_EXE="$<TARGET_FILE:daasim>")
endfunction()

daasim_add_binary_test(detect_command_test DEPS daasim::app ${OpenCV_LIBS})
daasim_add_binary_test(output_dir_test)
daasim_add_binary_test(main_test)
daasim_add_binary_test(run_command_test DEPS daasim::app nlohmann_json::nlohmann_json LABELS e2e)
daasim_add_binary_test(export_score_test
  DEPS daasim::app nlohmann_json::nlohmann_json ${OpenCV_LIBS} LABELS e2e)
daasim_add_binary_test(sweep_command_test DEPS daasim::study nlohmann_json::nlohmann_json LABELS e2e)
if(DAASIM_WITH_MPI AND MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(sweep_command_test PRIVATE DAASIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
daasim_add_binary_test(shipped_studies_test LABELS e2e)
