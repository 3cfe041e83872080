daasim_add_module(airspace
  SOURCES src/model.cc src/correlated.cc src/engagement.cc
  DEPS daasim::core daasim::sim Eigen3::Eigen)
# The shipped model file is found in the source tree unless $DAASIM_ASSETS points
# elsewhere, like scenarios/ finds the likelihood table.
target_compile_definitions(daasim_airspace PRIVATE
  DAASIM_DEFAULT_ASSET_DIR="${PROJECT_SOURCE_DIR}/assets")
