# The codecs module: loaded on first use (this binary links daasim_media only), round trips.
daasim_add_test(media_test SOURCES codecs_test.cc DEPS daasim::media)
