# render benchmarks (filled by the render work)
