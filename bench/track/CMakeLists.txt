# Tracker::Update per frame and MeasureExtentPx per declaration, one core.
daasim_add_bench(track_bench SOURCES track_bench.cc DEPS daasim::track)
