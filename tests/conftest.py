"""Settings for the whole test session.

The tests run numba's kernels on one thread, in one test process per core (pytest-xdist,
``-n auto`` in pyproject.toml). Their problems are small (hundreds to a few thousand
particles), and on 2 cores waking numba's second OpenMP thread for every parallel loop costs
more than the thread saves: measured on 2 cores, the coupled crack and FSI case tests took
92 s on two threads and 41 s on one (docs/benchmarks.md, "Threads"). Most of a first run is
numba compiling and caching the kernels, which one process cannot spread over the cores; two
processes took the fast tier from 6:23 to 3:31 on 2 cores with an empty cache (each process
then compiles into a cache of its own, below). A run's result
does not depend on the thread count (gather kernels); the tests that check this set both
counts themselves: one and numba.config.NUMBA_NUM_THREADS (all numba may use).
"""

import os

# Each test process keeps its own numba cache. numba's on-disk cache is not safe for two
# processes that compile the same function at once: each reads the function's index, finds
# the same number of entries, and writes its code under the same data file's name, so the
# index can end up naming a file that holds the other process's specialisation. A later run
# then loads the wrong machine code without a word (seen on 2 cores: after two test processes
# had shared the package's cache, the Turek-Hron FSI1 case from it differed from the same code
# with a fresh cache by 16 % in u_y(A) at 4 s). With -n 0 the tests take a cache slot as any
# lagfsi process does (lagfsi.numba_cache).
_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER:
    _ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(_ROOT, ".pytest_cache", "numba", _WORKER)

import numba  # noqa: E402
import pytest  # noqa: E402

#: At most this many test processes: each compiles the kernels it meets and holds ~1 GB.
MAX_WORKERS = 8


def pytest_configure(config):
    numba.set_num_threads(1)
    if _WORKER:  # numba read its settings on import: make sure they are this process's
        assert numba.config.CACHE_DIR == os.environ["NUMBA_CACHE_DIR"], numba.config.CACHE_DIR


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_auto_num_workers(config) -> int:
    """``-n auto``: one process per core, at most :data:`MAX_WORKERS`."""
    return max(1, min(os.cpu_count() or 1, MAX_WORKERS))
