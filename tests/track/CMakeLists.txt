daasim_add_test(track_test
  SOURCES geometry_test.cc tracker_test.cc size_filter_test.cc extent_test.cc threat_test.cc
          stats_test.cc
  DEPS daasim::track)
