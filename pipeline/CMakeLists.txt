daasim_add_module(pipeline
  SOURCES src/groundtruth.cc src/json_file.cc
  DEPS daasim::core daasim::sim daasim::eval nlohmann_json::nlohmann_json)
