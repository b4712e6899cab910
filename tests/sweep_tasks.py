"""Task wrappers for the sweep tests, shipped to Dask workers by value."""

import os

from lagfsi.run.sweep import _run_one


def die_once(case_data, folder, run_dir, params, key=""):
    """Kill the worker process the first time a run with marker params is attempted."""
    marker = os.path.join(os.path.dirname(run_dir), f".died-{os.path.basename(run_dir)}")
    if params.get("materials.steel.nu") == 0.25 and not os.path.exists(marker):
        open(marker, "w").close()
        os.makedirs(run_dir, exist_ok=True)  # the attempt had begun, as _run_one marks it
        with open(os.path.join(run_dir, ".attempts"), "w") as fh:
            fh.write("1")
        os._exit(1)  # the worker dies mid-run
    return _run_one(case_data, folder, run_dir, params, key)


def report_cache(case_data, folder, run_dir, params, key=""):
    """A run that only says which process ran it and which numba cache that process uses."""
    import time

    import numba

    time.sleep(0.5)  # long enough for both workers to take runs
    return {"run": os.path.basename(run_dir), "key": key, **params, "status": "converged",
            "pid": os.getpid(), "cache": numba.config.CACHE_DIR}  # fmt: skip
