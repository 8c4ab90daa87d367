# Benchmarks (never pass/fail tests): figures go to BENCHMARKS.md.
