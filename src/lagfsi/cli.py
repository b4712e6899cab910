"""Command line: ``lagfsi run | info | validate | sweep | cases``. A thin layer over the Python
API (:mod:`lagfsi.case`, :mod:`lagfsi.run`, :mod:`lagfsi.validation`)."""

from __future__ import annotations

import os
import pathlib
import sys

import click

from .errors import InputError, SimulationError


def _case_path(case_file: str) -> pathlib.Path:
    """A case file's path, or a built-in case's by name (``lagfsi run cantilever``)."""
    p = pathlib.Path(case_file)
    if p.exists() or p.suffix == ".toml" or os.sep in case_file:
        return p
    from .validation import cases

    return cases.path(case_file)


def _load(case_file: str):
    from .case import Case

    return Case.load(_case_path(case_file))


def _exit_interrupted() -> None:
    """Exit with status 130 after an interrupt that was handled."""
    # CPython 3.11 remembers a KeyboardInterrupt raised inside exec'd code (numba compiles
    # through exec) even once it was caught, and then `python -m lagfsi.cli` ends by SIGINT
    # instead of with this status; an exec that finishes clears that flag.
    exec("pass")
    sys.exit(130)


@click.group()
@click.version_option(package_name="lagfsi")
def main() -> None:
    """lagfsi: meshless Lagrangian particle mechanics for solids, fluids and FSI."""


@main.command()
@click.argument("case_file")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Output folder (default: out/<case name>).",
)
@click.option(
    "--restart",
    type=click.Path(dir_okay=False, exists=True),
    default=None,
    help="Continue from this checkpoint (.npz) of the same case.",
)
@click.option(
    "--quiet", is_flag=True, help="No progress on the terminal (the log file still gets it)."
)
@click.option(
    "--overwrite", is_flag=True, help="Replace the files of an earlier run in the output folder."
)
@click.option(
    "--live", is_flag=True,
    help="Watch the run in a window as it goes (PyVista; without a display the run goes on "
    "without it).",
)  # fmt: skip
@click.option(
    "--field", default=None,
    help="The field the live view, movie and screenshot colour by: damage, displacement, "
    "velocity, von_mises, pressure or density (default: damage when a material can break, "
    "else pressure with water, else von_mises).",
)  # fmt: skip
@click.option(
    "--movie", type=click.Path(dir_okay=False), default=None,
    help="Write a movie of the run (.mp4 or .gif), one frame per output frame.",
)  # fmt: skip
@click.option(
    "--screenshot", type=click.Path(dir_okay=False), default=None,
    help="Keep the view of the last state as a PNG.",
)  # fmt: skip
def run(
    case_file: str, out_dir: str | None, restart: str | None, quiet: bool, overwrite: bool,
    live: bool, field: str | None, movie: str | None, screenshot: str | None,
) -> None:  # fmt: skip
    """Run a case file (TOML, or a built-in case by name): ParaView series, CSV series,
    checkpoints, log and summary; with --live a window that shows it as it goes."""
    from .run import ViewRequest, run_case

    try:
        out_dir = out_dir or os.path.join("out", _case_path(case_file).stem)
        view = ViewRequest(live=live, field=field, movie=movie, screenshot=screenshot)
        summary = run_case(
            _load(case_file), out_dir, restart=restart, quiet=quiet, overwrite=overwrite,
            view=view,
        )  # fmt: skip
    except InputError as exc:
        raise click.ClickException(str(exc)) from exc
    except SimulationError as exc:
        raise click.ClickException(f"the run stopped: {exc}") from exc
    except KeyboardInterrupt:
        ckpt = os.path.join(out_dir, "checkpoint.npz")
        if os.path.exists(ckpt):
            click.echo(f"interrupted: checkpoint in {ckpt} (continue with --restart {ckpt})",
                       err=True)  # fmt: skip
        else:
            click.echo(f"interrupted: no checkpoint written (see {out_dir}/run.log)", err=True)
        _exit_interrupted()
    if summary.get("status") == "not converged":
        click.echo("the static solve did not converge (see summary.json)", err=True)
        sys.exit(1)


@main.command()
@click.argument("case_file")
def info(case_file: str) -> None:
    """Print particle counts, time step, run-time and memory estimates, and the methods."""
    from .run import describe_case

    try:
        click.echo(describe_case(_load(case_file)))
    except InputError as exc:
        raise click.ClickException(str(exc)) from exc


@main.command()
@click.option("--copy", "copy_to", type=click.Path(file_okay=False), default=None,
              help="Copy the built-in case files into this folder.")  # fmt: skip
def cases(copy_to: str | None) -> None:
    """List the built-in case files (validation cases and examples); run one by name."""
    from .validation import cases as builtin

    for name in builtin.names():
        p = builtin.path(name)
        first = next(
            (ln[1:].strip() for ln in p.read_text().splitlines() if ln.startswith("#")), ""
        )
        click.echo(f"{name:12s} {first}")
    click.echo(f"\nfiles in {builtin.CASES_DIR}; run one with `lagfsi run NAME`", err=True)
    if copy_to:
        os.makedirs(copy_to, exist_ok=True)
        for name in builtin.names():
            target = os.path.join(copy_to, f"{name}.toml")
            pathlib.Path(target).write_text(builtin.path(name).read_text())
        click.echo(f"copied {len(builtin.names())} case files to {copy_to}", err=True)


@main.command()
@click.argument("case", required=False)
@click.option(
    "--full",
    is_flag=True,
    help="Run the whole validation suite (about 45 minutes on 2 cores) but the cases of over "
    "an hour (Turek & Hron FSI2 and FSI3), which run by name.",
)
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False),
    help="Write the result(s) as JSON to this file (atomically).",
)
@click.option(
    "--report",
    "report_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Write the report (Markdown, HTML, PNG plots) into this folder "
    "(default: validation-report when no CASE is named).",
)
@click.option(
    "--results",
    "results_path",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write the full results table (Markdown, as docs/results.md) to this file.",
)
def validate(
    case: str | None,
    full: bool,
    json_path: str | None,
    report_dir: str | None,
    results_path: str | None,
) -> None:
    """Check lagfsi against analytical references and print the table.

    Without CASE: the quick start (a few cases, under 2 minutes on 2 cores, with a summary
    picture in the report folder); --full runs every case but the long ones (FSI2, FSI3: run
    them by name). Exits with status 1 if any quantity misses its target.
    """
    from .validation import (
        CASES,
        LONG,
        QUICK,
        format_table,
        run_case,
        summary_figure,
        write_json_atomic,
        write_report,
        write_results,
    )

    if case is not None and case not in CASES:
        raise click.ClickException(
            f"case = {case!r} is not allowed: expected one of {sorted(CASES)}"
        )
    if case is not None and full:
        raise click.ClickException("--full runs every case: name no CASE with it")
    names = [case] if case else ([c for c in CASES if c not in LONG] if full else list(QUICK))
    if case is None and report_dir is None:
        report_dir = "validation-report"
    what = case or ("the full validation suite" if full else "the quick start")
    click.echo(f"lagfsi validate: {what} ({len(names)} case(s))", err=True)
    results = []
    try:
        for name in names:
            click.echo(f"running {name} ...", err=True)
            try:
                r = run_case(name, out_dir=report_dir)
            except (InputError, SimulationError) as exc:
                raise click.ClickException(f"{name}: {exc}") from exc
            state = "pass" if r.passed else "FAIL"
            click.echo(f"  {name}: {state} in {r.wall_time_s:.1f} s", err=True)
            results.append(r)
    except KeyboardInterrupt:
        click.echo(f"interrupted: reporting the {len(results)} case(s) finished", err=True)
    click.echo(format_table(results))
    if json_path:
        data = (
            results[0].to_dict()
            if case and results
            else {"cases": [r.to_dict() for r in results], "pass": all(r.passed for r in results)}
        )
        write_json_atomic(json_path, data)
        click.echo(f"wrote {json_path}", err=True)
    if report_dir and results:
        figure = summary_figure(results, os.path.join(report_dir, "summary.png"))
        path = write_report(results, report_dir, summary=figure)
        click.echo(f"wrote {path} and the picture {figure}", err=True)
    if results_path and results:
        click.echo(f"wrote {write_results(results, results_path)}", err=True)
    failed = [r.case for r in results if not r.passed]
    if failed:
        click.echo(f"targets missed in: {', '.join(failed)}", err=True)
        sys.exit(1)
    if len(results) < len(names):
        _exit_interrupted()


@main.command()
@click.argument("case_file")
@click.option(
    "--set",
    "sets",
    multiple=True,
    metavar="KEY=V1,V2,...",
    help="A case-file key and its values (dotted path, e.g. simulation.dx=0.01,0.005). "
    "Several --set give their product.",
)
@click.option(
    "--table",
    type=click.Path(dir_okay=False, exists=True),
    default=None,
    help="A CSV file: one run per row, the header names the keys.",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Sweep folder (default out/sweep-<case name>).",
)
@click.option(
    "--workers",
    type=click.IntRange(min=1),
    default=None,
    help="Local Dask workers (default: one per core).",
)
@click.option(
    "--scheduler",
    default=None,
    help="Address of an existing Dask scheduler (its workers must not share one NUMBA_CACHE_DIR: docs/user-guide.md).",
)
@click.option("--resume", is_flag=True, help="Skip runs whose results are already complete.")
def sweep(
    case_file: str,
    sets: tuple[str, ...],
    table: str | None,
    out_dir: str | None,
    workers: int | None,
    scheduler: str | None,
    resume: bool,
) -> None:
    """Run every combination of case-file values on Dask and write one results table."""
    from .run import parse_set, read_table, run_sweep

    try:
        path = _case_path(case_file)
        out_dir = out_dir or os.path.join("out", f"sweep-{path.stem}")
        if not path.is_file():
            raise InputError("case file", str(path), "an existing TOML file or a built-in case")
        settings = dict(parse_set(s) for s in sets)
        rows = read_table(table) if table else None
        results = run_sweep(
            str(path),
            settings,
            rows,
            out_dir,
            workers=workers,
            scheduler=scheduler,
            resume=resume,
            progress=lambda m: click.echo(m, err=True),
        )
    except InputError as exc:
        raise click.ClickException(str(exc)) from exc
    except KeyboardInterrupt:
        click.echo(
            f"interrupted: the runs finished so far are in {out_dir}/results.csv; continue "
            "with --resume",
            err=True,
        )
        _exit_interrupted()
    failed = [r for r in results if r.get("status") == "failed"]
    click.echo(f"{len(results)} runs, {len(failed)} failed: {out_dir}/results.csv")


if __name__ == "__main__":  # pragma: no cover
    main()
