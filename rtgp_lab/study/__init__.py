"""Speed-versus-accuracy studies and the benchmark (``rtgp bench``, ``rtgp study NAME``).

Times are medians of warm repeats; the first call in a process (numba JIT compile or cache
load) is measured and reported apart. Timing never goes in a test's assertion.
"""
