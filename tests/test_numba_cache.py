"""Each process that lagfsi starts beside others compiles into a numba cache of its own
(lagfsi.numba_cache): two processes compiling into one cache at once can corrupt it."""

import os
import subprocess
import sys

import cloudpickle

import tests.sweep_tasks as tasks
from lagfsi import numba_cache
from lagfsi.run.sweep import sweep
from lagfsi.validation.cases import CASES_DIR

cloudpickle.register_pickle_by_value(tasks)
MODULE = numba_cache.__file__
# claim a slot with the module alone (no numba), say which, and hold it until stdin closes
HOLD = (
    "import importlib.util, sys; s = importlib.util.spec_from_file_location('c', sys.argv[1]); "
    "c = importlib.util.module_from_spec(s); s.loader.exec_module(c); "
    "print(c.claim(sys.argv[2]), flush=True); sys.stdin.read()"
)


def _holder(root):
    p = subprocess.Popen([sys.executable, "-c", HOLD, MODULE, str(root)], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, text=True)  # fmt: skip
    return p, p.stdout.readline().strip()


def test_living_processes_never_share_a_slot_and_a_freed_one_is_taken_again(tmp_path):
    held = [_holder(tmp_path) for _ in range(3)]
    assert [slot for _, slot in held] == [str(tmp_path / f"slot-{k}") for k in range(3)]
    held[1][0].stdin.close()  # the second process ends: its lock goes with it
    held[1][0].wait()
    again, slot = _holder(tmp_path)
    assert slot == str(tmp_path / "slot-1")
    for p in [again] + [p for p, _ in held]:
        if p.poll() is None:
            p.stdin.close()
            p.wait()


def _cache_of_a_new_process(**env):
    code = "import lagfsi, numba; print(numba.config.CACHE_DIR)"
    env = {k: v for k, v in {**os.environ, **env}.items() if v is not None}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)  # fmt: skip
    return out.stdout.strip()


def test_a_lagfsi_process_compiles_into_a_slot_of_its_own(tmp_path):
    given = _cache_of_a_new_process(**{numba_cache.SLOTS_VARIABLE: str(tmp_path)})
    assert given == str(tmp_path / "slot-0")
    # by default, under the user's cache folder; a NUMBA_CACHE_DIR of one's own is kept
    default = _cache_of_a_new_process(NUMBA_CACHE_DIR=None, XDG_CACHE_HOME=str(tmp_path / "c"),
                                      **{numba_cache.SLOTS_VARIABLE: None})  # fmt: skip
    assert default == str(tmp_path / "c" / "lagfsi" / "numba" / "slot-0")
    own = _cache_of_a_new_process(NUMBA_CACHE_DIR=str(tmp_path / "own"),
                                  **{numba_cache.SLOTS_VARIABLE: None})  # fmt: skip
    assert own == str(tmp_path / "own")


def test_a_sweeps_workers_each_compile_into_a_cache_of_their_own(tmp_path):
    rows = sweep(str(CASES_DIR / "shear.toml"), {"materials.steel.nu": [0.2, 0.25, 0.3, 0.35]},
                 out_dir=str(tmp_path / "sw"), workers=2, task=tasks.report_cache)  # fmt: skip
    root = numba_cache.workers_root()
    cache_of = {}
    for r in rows:
        assert cache_of.setdefault(r["pid"], r["cache"]) == r["cache"]
        assert os.path.dirname(r["cache"]) == root and r["cache"] != os.environ.get(
            "NUMBA_CACHE_DIR"
        )
    assert len(set(cache_of.values())) == len(cache_of)  # one cache per worker process
    assert numba_cache.SLOTS_VARIABLE not in os.environ  # the parent's environment restored
