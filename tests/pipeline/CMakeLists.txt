daasim_add_test(pipeline_test SOURCES groundtruth_test.cc DEPS daasim::pipeline)
