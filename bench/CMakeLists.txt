# Benchmarks: wall time and memory, never asserted in tests.
