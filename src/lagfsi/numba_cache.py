"""Which on-disk numba cache this process compiles into.

numba's cache (``cache=True``) is not safe for two processes that compile the same function at
the same time: each reads the function's index, sees the same number of entries and writes its
code under the same data file's name, so the index can end up pointing one signature at the
other process's machine code, which a later run loads without a word (docs/design-notes.md,
"numba's on-disk cache and several processes"). So each lagfsi process takes a cache of its
own, a *slot*: ``<root>/slot-K``, the first one that no living process holds. A slot is held by
an exclusive lock on ``<root>/slot-K.lock`` for the life of the process, so two living
processes never share one, and later runs reuse the slots' compiled code: a run alone always
finds slot 0.

The root is ``$LAGFSI_NUMBA_CACHE_SLOTS`` when set, else ``~/.cache/lagfsi/numba``
(:func:`default_root`). A process started with ``NUMBA_CACHE_DIR`` and without
``LAGFSI_NUMBA_CACHE_SLOTS`` keeps that folder (its owner's choice); processes that lagfsi
starts beside each other (a Dask sweep's workers) are given ``LAGFSI_NUMBA_CACHE_SLOTS``
(:func:`for_workers`), so that they do not inherit one folder between them.

A process *forked* from a lagfsi process (multiprocessing's "fork" start method, Linux's
default before Python 3.14) inherits its parent's slot and lock with numba already set up:
start such processes with "spawn" (as Dask and ``lagfsi sweep`` do).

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
_root = None  # the folder of that slot


def default_root() -> str:
    """The folder of the slots when :data:`SLOTS_VARIABLE` is unset:
    ``$NUMBA_CACHE_DIR/workers`` for the workers of a process that has a cache folder of its
    own (a test process), else ``$XDG_CACHE_HOME/lagfsi/numba`` (``~/.cache`` without
    XDG_CACHE_HOME)."""
    own = os.environ.get("NUMBA_CACHE_DIR")
    if own:
        return os.path.join(own, "workers")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "lagfsi", "numba")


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
    """Point numba's cache (``NUMBA_CACHE_DIR``) at a slot that this process holds, under
    :data:`SLOTS_VARIABLE`'s folder or :func:`default_root`; returns that folder. None, and
    numba's cache left as it is, for a process given ``NUMBA_CACHE_DIR`` but not the slots'
    folder, or where the folder cannot be written. Idempotent."""
    root = os.environ.get(SLOTS_VARIABLE)
    if not root:
        if os.environ.get("NUMBA_CACHE_DIR"):
            return None
        root = default_root()
    global _root
    if _held is None:
        try:
            os.environ["NUMBA_CACHE_DIR"] = claim(root)
            _root = root
        except OSError:  # a read-only home: numba's own choice (beside the modules)
            return None
        numba_config = sys.modules.get("numba.core.config")
        if numba_config is not None:  # numba read its settings already: read them again
            numba_config.reload_config()
    return os.environ["NUMBA_CACHE_DIR"]


def workers_root() -> str:
    """The folder in which processes started from this one take their slots: this
    process's own slots' folder, or :func:`default_root` if it has none."""
    return os.path.abspath(os.environ.get(SLOTS_VARIABLE) or _root or default_root())


@contextlib.contextmanager
def for_workers(root: str | None = None) -> Iterator[str]:
    """Inside the block, processes started from this one take a numba cache slot of their own
    under ``root`` (default :func:`workers_root`), through the environment they inherit. Keep
    the block open as long as the workers may be (re)started. Yields the root."""
    root = os.path.abspath(root or workers_root())
    before = os.environ.get(SLOTS_VARIABLE)
    os.environ[SLOTS_VARIABLE] = root
    try:
        yield root
    finally:
        if before is None:
            os.environ.pop(SLOTS_VARIABLE, None)
        else:
            os.environ[SLOTS_VARIABLE] = before
