daasim_add_module(track
  SOURCES src/geometry.cc src/tracker.cc src/size_filter.cc src/extent.cc src/threat.cc
          src/stats.cc
  DEPS daasim::core Eigen3::Eigen)
