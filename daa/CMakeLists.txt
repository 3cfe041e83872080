daasim_add_module(daa
  SOURCES src/manoeuvre.cc src/outcome.cc src/risk_ratio.cc src/kinematic_run.cc
  DEPS daasim::core daasim::sim Eigen3::Eigen)
