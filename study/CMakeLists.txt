# Sweeps and studies: the sweep runner (workers, MPI, shards, resume, merge), the typed
# results row, and the report's statistics. Each case is a pipeline::RunScenario.
daasim_add_module(study
  SOURCES src/results_row.cc src/results_log.cc src/case_runner.cc src/sweep_runner.cc
          src/merge.cc src/report.cc
  DEPS daasim::core daasim::eval daasim::scenarios daasim::pipeline daasim::daa
       nlohmann_json::nlohmann_json)
# MPI for `mpirun -n N daasim sweep` (when found).
if(DAASIM_WITH_MPI AND MPI_C_FOUND)
  target_link_libraries(daasim_study PRIVATE MPI::MPI_C)
  target_compile_definitions(daasim_study PRIVATE DAASIM_WITH_MPI)
endif()
