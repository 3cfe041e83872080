# The parametric sensor tier (issue 15 item 6): a per-frame sensor model fitted from
# image-in-the-loop runs and sampled instead of rendering.
daasim_add_module(surrogate
  SOURCES src/sensor_model.cc src/fit.cc src/sample.cc src/model_json.cc src/validate.cc
  DEPS daasim::core Eigen3::Eigen)
target_link_libraries(daasim_surrogate PRIVATE nlohmann_json::nlohmann_json)
