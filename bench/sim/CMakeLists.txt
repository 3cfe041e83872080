# sim benchmarks (filled by the sim work)
