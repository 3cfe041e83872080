daasim_add_test(pipeline_test
  SOURCES detector_set_test.cc frame_source_test.cc groundtruth_test.cc objects_truth_test.cc
          horizon_test.cc detect_test.cc
  DEPS daasim::pipeline ${OpenCV_LIBS})
target_include_directories(pipeline_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/app
                           ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(pipeline_test PRIVATE PkgConfig::LIBDEFLATE)  # png_test_writer.h
# Runs whole (short) engagements: sim, render, detect, score.
daasim_add_test(engagement_run_test
  SOURCES engagement_run_test.cc
  DEPS daasim::pipeline LABELS e2e)
# The external-detector protocol: fake detectors and the Python example (python3-opencv).
daasim_add_test(external_detector_test
  SOURCES external_detector_test.cc
  DEPS daasim::pipeline)
target_include_directories(external_detector_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/app)
# The closed detect-and-avoid loop: both tiers, paired outcomes, bad input.
daasim_add_test(closed_loop_test
  SOURCES closed_loop_test.cc
  DEPS daasim::pipeline LABELS e2e)
# Traffic and birds rendered: every object's centroid against its truth (needs GL).
daasim_add_test(objects_view_test SOURCES objects_view_test.cc DEPS daasim::pipeline LABELS render)
# The horizon split's per-frame allocations, counted by replacing operator new (its own
# binary, so no other test runs under the counter).
daasim_add_test(horizon_alloc_test SOURCES horizon_alloc_test.cc DEPS daasim::pipeline)
