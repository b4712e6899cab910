"""Settings for the whole test session.

The tests run numba's kernels on one thread. Their problems are small (hundreds to a few
thousand particles), and on 2 cores waking numba's second OpenMP thread for every parallel
loop costs more than the thread saves: measured on 2 cores, the coupled crack and FSI case
tests took 92 s on two threads and 41 s on one (docs/benchmarks.md, "Threads"). A run's result
does not depend on the thread count (gather kernels); the tests that check this set both
counts themselves: one and numba.config.NUMBA_NUM_THREADS (all numba may use).
"""

import numba


def pytest_configure(config):
    numba.set_num_threads(1)
