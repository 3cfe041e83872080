# Lucas-Kanade lives in OpenCV's video module, which the top level does not ask for.
find_package(OpenCV REQUIRED COMPONENTS core imgproc video)
daasim_add_module(stabilize
  SOURCES src/stabilizer.cc src/warp.cc src/rotation.cc src/texture.cc src/image_motion.cc
          src/phase_motion.cc
  DEPS daasim::core Eigen3::Eigen opencv_core opencv_imgproc opencv_video)
target_include_directories(daasim_stabilize PUBLIC ${OpenCV_INCLUDE_DIRS})
