# benchmarks (issue 6)
