# Image files and video (OpenCV imgcodecs + videoio) in a module loaded on first use
# (include/daasim/media/codecs.h says why): daasim links daasim_media, which links neither.
add_library(daasim_media_codecs MODULE src/codecs_module.cc)
target_link_libraries(daasim_media_codecs PRIVATE opencv_core opencv_imgcodecs opencv_videoio
                      daasim_options)
target_include_directories(daasim_media_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)

daasim_add_module(media
  SOURCES src/codecs.cc
  DEPS daasim::core opencv_core)
target_compile_definitions(daasim_media PRIVATE
  DAASIM_MEDIA_MODULE_PATH="$<TARGET_FILE:daasim_media_codecs>")
# Whatever links daasim_media gets the module built too.
add_dependencies(daasim_media daasim_media_codecs)
