"""Which on-disk numba cache this process compiles into.

numba's cache (``cache=True``) is not safe for two processes that compile the same function at
the same time: each reads the function's index, sees the same number of entries and writes its
code under the same data file's name, so the index can end up pointing one signature at the
other process's machine code, which a later run loads without a word (docs/design-notes.md,
"numba's on-disk cache and several processes"). A run in one process uses the package's cache.
Processes that lagfsi starts side by side (a Dask sweep's workers, :func:`for_workers`) each
take a cache of their own instead: a *slot*, ``<root>/slot-K``, the first one that no living
process holds. A slot is held by an exclusive lock on ``<root>/slot-K.lock`` for the life of
the process, so two living processes never share one, and later sweeps reuse the slots'
compiled code.

This module imports nothing from numba: :func:`claim_from_environment` must run before numba
reads its settings (``lagfsi/__init__.py`` calls it first of all).
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator

#: The environment variable naming the folder of slots [a path]; set for worker processes.
SLOTS_VARIABLE = "LAGFSI_NUMBA_CACHE_SLOTS"

_held = None  # the open lock file of this process's slot: kept open as long as it lives


def default_root() -> str:
    """The folder of the workers' slots: ``$NUMBA_CACHE_DIR/workers`` when this process has a
    cache folder of its own (a test process), else ``$XDG_CACHE_HOME/lagfsi/numba-workers``
    (``~/.cache`` without XDG_CACHE_HOME)."""
    own = os.environ.get("NUMBA_CACHE_DIR")
    if own:
        return os.path.join(own, "workers")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "lagfsi", "numba-workers")


def claim(root: str) -> str:
    """Take the first free slot under ``root`` for this process; returns its folder. Where
    file locks are not available (no fcntl), a folder named by the process id (compiled
    afresh by each process)."""
    global _held
    os.makedirs(root, exist_ok=True)
    try:
        import fcntl
    except ImportError:  # not POSIX: a folder no other living process can have
        return os.path.join(root, f"pid-{os.getpid()}")
    k = 0
    while True:
        fh = open(os.path.join(root, f"slot-{k}.lock"), "a")  # noqa: SIM115 - held open
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # another living process holds it
            fh.close()
            k += 1
            continue
        _held = fh
        return os.path.join(root, f"slot-{k}")


def claim_from_environment() -> str | None:
    """If :data:`SLOTS_VARIABLE` is set, point numba's cache (``NUMBA_CACHE_DIR``) at a slot
    of its folder that this process holds; returns that folder, or None where the variable is
    unset (the cache numba chooses: the package's). Idempotent."""
    root = os.environ.get(SLOTS_VARIABLE)
    if not root:
        return None
    if _held is None:
        os.environ["NUMBA_CACHE_DIR"] = claim(root)
        numba_config = sys.modules.get("numba.core.config")
        if numba_config is not None:  # numba read its settings already: read them again
            numba_config.reload_config()
    return os.environ["NUMBA_CACHE_DIR"]


@contextlib.contextmanager
def for_workers(root: str | None = None) -> Iterator[str]:
    """Inside the block, processes started from this one take a numba cache slot of their own
    under ``root`` (default :func:`default_root`), through the environment they inherit. Keep
    the block open as long as the workers may be (re)started. Yields the root."""
    root = os.path.abspath(root or os.environ.get(SLOTS_VARIABLE) or default_root())
    before = os.environ.get(SLOTS_VARIABLE)
    os.environ[SLOTS_VARIABLE] = root
    try:
        yield root
    finally:
        if before is None:
            os.environ.pop(SLOTS_VARIABLE, None)
        else:
            os.environ[SLOTS_VARIABLE] = before
