"""Parameter sweeps on Dask: every combination of case-file values, one task per run.

``sweep(case_file, settings={"simulation.dx": [0.01, 0.005]}, out_dir="out/sweep")`` runs the
product of the values (or the rows of a CSV table) on a Dask ``LocalCluster`` sized to the
machine, or on an existing cluster (``scheduler="tcp://host:8786"``). Each run writes its own
output folder ``run_NNNN`` (see :mod:`lagfsi.run`); the sweep writes ``results.csv`` and
``results.json`` (parameters, the run's summary numbers, wall time, status) after every
finished run, atomically.

Each run is keyed by a hash of its whole case (the base case with the run's values set), kept
in its folder's ``sweep_row.json``. ``resume=True`` reuses a finished run only when its key
matches, wherever its folder is, and runs everything else in a free folder: a sweep resumed
with other values never takes one run for another, and the results table keeps every finished
run of the folder, old and new. Without ``resume`` a folder that already holds a sweep is
refused. A run that raises is recorded as failed and the sweep goes on; a run whose worker
dies is retried once on another worker, which continues from the run's checkpoint if it wrote
one, and the row says that an attempt was lost.

Keys are dotted paths into the case file (list items by index): ``simulation.dx``,
``bodies.0.shape.radius``, ``conditions.1.traction.1``. Values are TOML scalars.
"""

from __future__ import annotations

import contextlib
import copy
import csv
import glob
import hashlib
import io
import itertools
import json
import logging
import os
import time
import tomllib
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from .. import numba_cache
from ..case import Case
from ..errors import InputError
from ..io import write_text_atomic

log = logging.getLogger("lagfsi.run.sweep")
DONE = ("finished", "converged")


def parse_set(option: str) -> tuple[str, list[Any]]:
    """``KEY=V1,V2,...`` -> (KEY, [values]); each value is read as a TOML scalar."""
    if "=" not in option:
        raise InputError("--set", option, "KEY=V1,V2,... (e.g. simulation.dx=0.01,0.005)")
    key, _, values = option.partition("=")
    return key.strip(), [_scalar(v.strip(), key) for v in values.split(",") if v.strip()]


def _scalar(text: str, key: str) -> Any:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text  # a bare word: a string (e.g. a model name)


def read_table(path: str) -> list[dict[str, Any]]:
    """Rows of a CSV file whose header names case-file keys."""
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as exc:
        raise InputError("--table", path, f"a readable CSV file ({exc.strerror})") from None
    if not rows:
        raise InputError("--table", path, "a CSV file with a header and at least one row")
    return [{k.strip(): _scalar(v.strip(), k) for k, v in r.items()} for r in rows]


def combinations(
    settings: dict[str, Sequence[Any]] | None = None, rows: list[dict[str, Any]] | None = None
) -> list[dict[str, Any]]:
    """The runs of a sweep: the product of ``settings`` values, times the table ``rows``."""
    settings = settings or {}
    for key, values in settings.items():
        if not values:
            raise InputError(f"--set {key}", values, "at least one value")
    keys = list(settings)
    product = [dict(zip(keys, vals, strict=True)) for vals in itertools.product(*settings.values())]
    if rows:
        return [{**r, **p} for r in rows for p in product]
    return product


def apply(data: dict[str, Any], params: dict[str, Any]) -> dict[str, Any]:
    """A copy of the case dict with each dotted key set to its value."""
    out = copy.deepcopy(data)
    for key, value in params.items():
        node: Any = out
        parts = key.split(".")
        for k, part in enumerate(parts):
            last = k == len(parts) - 1
            idx: Any = int(part) if part.isdigit() else part
            try:
                if last:
                    if isinstance(node, list):
                        node[idx] = value
                    elif isinstance(node, dict):
                        node[idx] = value
                    else:
                        raise TypeError
                else:
                    node = node[idx]
            except (KeyError, IndexError, TypeError):
                raise InputError(
                    f"sweep key {key}", value, f"a path into the case file ({part!r} not found)"
                ) from None
    return out


def run_key(case_data: dict[str, Any]) -> str:
    """The key of a run: a hash of its whole case (the values of every key, in any order)."""
    text = json.dumps(case_data, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _run_one(
    case_data: dict[str, Any], folder: str, run_dir: str, params: dict[str, Any], key: str = ""
) -> dict[str, Any]:
    """One sweep task (runs on a worker): build, run, summarise; errors become a failed row. A
    second attempt at the same run (its first worker was lost) continues from the run's
    checkpoint, if the first wrote one, and the row records the lost attempt."""
    from .common import run_case

    t0 = time.perf_counter()
    row: dict[str, Any] = {"run": os.path.basename(run_dir), "key": key, **params}
    os.makedirs(run_dir, exist_ok=True)
    marker = os.path.join(run_dir, ".attempts")
    attempts = 1 + (int(open(marker).read() or 0) if os.path.exists(marker) else 0)
    write_text_atomic(marker, str(attempts))
    restart = None
    if attempts > 1:
        ckpt = os.path.join(run_dir, "checkpoint.npz")
        restart = ckpt if os.path.exists(ckpt) else None
        row["lost_attempts"] = attempts - 1
        row["note"] = f"{attempts - 1} earlier attempt(s) stopped with their worker; " + (
            "continued from the run's checkpoint" if restart else "no checkpoint: from t = 0"
        )
    try:
        case = Case.from_dict(case_data, folder)
        summary = run_case(case, run_dir, restart=restart, quiet=True, overwrite=True)
        row["status"] = summary["status"]
        if restart:
            row["continued_from_step"] = summary["restarted_from"]["step"]
        for k in ("iterations", "residual", "step", "time_s"):
            if k in summary:
                row[k] = summary[k]
        row.update(
            {k: v for k, v in summary.get("final", {}).items() if k not in ("step", "time_s")}
        )
    except Exception as exc:  # noqa: BLE001 - a failing run is recorded, the sweep goes on
        row["status"] = "failed"
        row["error"] = f"{type(exc).__name__}: {exc}"
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def _row(run_dir: str) -> dict[str, Any] | None:
    """The recorded row of a run folder, or None."""
    path = os.path.join(run_dir, "sweep_row.json")
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return json.load(fh)


def write_results(out_dir: str, rows: list[dict[str, Any]]) -> None:
    """results.csv and results.json, atomically: every recorded run, in folder order."""
    rows = sorted(rows, key=lambda r: r["run"])
    write_text_atomic(
        os.path.join(out_dir, "results.json"), json.dumps(rows, indent=2, default=float)
    )
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=keys)
    w.writeheader()
    w.writerows(rows)
    write_text_atomic(os.path.join(out_dir, "results.csv"), buf.getvalue())


@contextlib.contextmanager
def local_cluster(workers: int) -> Iterator[Any]:
    """A Dask client on a ``LocalCluster`` of ``workers`` processes of one thread each, closed
    on leaving. Each worker compiles into a numba cache of its own (:mod:`lagfsi.numba_cache`:
    processes compiling into one cache at once can corrupt it)."""
    from dask.distributed import Client, LocalCluster

    with (
        numba_cache.for_workers(),
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def sweep(
    case_file: str,
    settings: dict[str, Sequence[Any]] | None = None,
    rows: list[dict[str, Any]] | None = None,
    out_dir: str = "out/sweep",
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: Callable[[str], None] | None = None,
    task: Callable[..., dict[str, Any]] = _run_one,
) -> list[dict[str, Any]]:
    """Run every combination on Dask; returns the result rows (also written to out_dir)."""
    from dask.distributed import Client, as_completed

    say = progress or log.info
    base = Case.load(case_file)  # checks the base case before anything is sent out
    data = tomllib.loads(base.text)
    runs = combinations(settings, rows)
    if not runs:
        raise InputError("sweep", "no runs", "--set KEY=V1,... or --table FILE")
    cases = [apply(data, p) for p in runs]
    for k, c in enumerate(cases):  # refuse a bad combination up front, naming it
        try:
            Case.from_dict(c, base.folder)
        except InputError as exc:
            raise InputError(f"sweep run {k} ({runs[k]})", exc.value, exc.allowed) from None
    os.makedirs(out_dir, exist_ok=True)
    keys = [run_key(c) for c in cases]
    recorded = {
        os.path.basename(d): _row(d) for d in sorted(glob.glob(os.path.join(out_dir, "run_*")))
    }
    recorded = {name: row for name, row in recorded.items() if row is not None}
    if recorded and not resume:
        raise InputError(
            "sweep folder", out_dir, f"a new folder, or resume to continue the sweep in it (it "
            f"holds {len(recorded)} recorded runs)",
        )  # fmt: skip
    finished = {r.get("key"): r for r in recorded.values() if r.get("status") in DONE}
    run_dirs: list[str] = []
    taken = set(recorded)
    todo = []
    results_of_plan: dict[int, dict[str, Any]] = {}
    for k, key in enumerate(keys):
        if key in finished:
            results_of_plan[k] = finished[key]
            run_dirs.append(os.path.join(out_dir, finished[key]["run"]))
            continue
        index = k
        while (
            f"run_{index:04d}" in taken and recorded.get(f"run_{index:04d}", {}).get("key") != key
        ):
            index += 1
        name = f"run_{index:04d}"
        taken.add(name)
        run_dirs.append(os.path.join(out_dir, name))
        todo.append(k)
    # every recorded run of the folder stays in the table (a rerun replaces its own row)
    results: list[dict[str, Any]] = list(recorded.values())
    for k in todo:  # a fresh count of attempts for the runs scheduled now
        with contextlib.suppress(FileNotFoundError):
            os.unlink(os.path.join(run_dirs[k], ".attempts"))
    say(f"sweep: {len(runs)} runs, {len(runs) - len(todo)} already complete, {len(todo)} to run")
    import dask

    with contextlib.ExitStack() as stack:
        stack.enter_context(dask.config.set({"distributed.scheduler.allowed-failures": 1}))
        if scheduler:
            client = stack.enter_context(Client(scheduler))
        else:
            client = stack.enter_context(local_cluster(workers or max(1, os.cpu_count() or 1)))
        futures = {
            client.submit(
                task,
                cases[k],
                str(base.folder),
                run_dirs[k],
                runs[k],
                keys[k],
                key=f"lagfsi-run-{k:04d}-{time.time_ns()}",
                retries=0,
            ): k
            for k in todo
        }
        t0 = time.perf_counter()
        failures = 0
        for n_done, fut in enumerate(as_completed(futures), start=1):
            k = futures[fut]
            try:
                row = fut.result()
            except Exception as exc:  # noqa: BLE001 - the worker died twice
                row = {
                    "run": os.path.basename(run_dirs[k]),
                    "key": keys[k],
                    **runs[k],
                    "status": "failed",
                    "error": f"worker lost: {type(exc).__name__}: {exc}",
                }
            os.makedirs(run_dirs[k], exist_ok=True)
            write_text_atomic(
                os.path.join(run_dirs[k], "sweep_row.json"), json.dumps(row, default=float)
            )
            results = [r for r in results if r["run"] != row["run"]] + [row]
            results_of_plan[k] = row
            failures += row["status"] == "failed"
            write_results(out_dir, results)
            wall = time.perf_counter() - t0
            eta = wall / n_done * (len(todo) - n_done)
            say(f"sweep: {n_done}/{len(todo)} done, {failures} failed, ETA {eta:.0f} s")
    write_results(out_dir, results)
    return [results_of_plan[k] for k in sorted(results_of_plan)]
