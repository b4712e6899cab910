"""Command line: ``lagfsi run | info | validate``. A thin layer over the Python API
(:mod:`lagfsi.case`, :mod:`lagfsi.runner`, :mod:`lagfsi.validation`)."""

from __future__ import annotations

import os
import sys

import click

from .errors import InputError, SimulationError


@click.group()
@click.version_option(package_name="lagfsi")
def main() -> None:
    """lagfsi: meshless Lagrangian particle mechanics for solids, fluids and FSI."""


@main.command()
@click.argument("case_file", type=click.Path(dir_okay=False))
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
def run(case_file: str, out_dir: str | None, restart: str | None, quiet: bool) -> None:
    """Run a case file (TOML): ParaView series, CSV series, checkpoints, log and summary."""
    from .case.solid import Case
    from .run.common import run_case

    out_dir = out_dir or os.path.join("out", os.path.splitext(os.path.basename(case_file))[0])
    try:
        case = Case.load(case_file)
        summary = run_case(case, out_dir, restart=restart, quiet=quiet)
    except InputError as exc:
        raise click.ClickException(str(exc)) from exc
    except SimulationError as exc:
        raise click.ClickException(f"the run stopped: {exc}") from exc
    except KeyboardInterrupt:
        click.echo(
            f"interrupted: checkpoint in {out_dir}/checkpoint.npz "
            f"(continue with --restart {out_dir}/checkpoint.npz)",
            err=True,
        )
        sys.exit(130)
    if summary.get("status") == "interrupted":
        click.echo(f"interrupted: the state at the interruption is in {out_dir}", err=True)
        sys.exit(130)
    if summary.get("status") == "not converged":
        click.echo("the static solve did not converge (see summary.json)", err=True)
        sys.exit(1)


@main.command()
@click.argument("case_file", type=click.Path(dir_okay=False))
def info(case_file: str) -> None:
    """Print particle counts, time step, run-time and memory estimates, and the methods."""
    from .case.solid import Case
    from .run.info import describe_case

    try:
        click.echo(describe_case(Case.load(case_file)))
    except InputError as exc:
        raise click.ClickException(str(exc)) from exc


@main.command()
@click.argument("case", required=False)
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
    help="Write a Markdown report with PNG plots into this folder.",
)
def validate(case: str | None, json_path: str | None, report_dir: str | None) -> None:
    """Run a built-in validation CASE (all of them if none is named) and print the table.

    Exits with status 1 if any quantity misses its target.
    """
    from .validation import CASES, format_table, run_case
    from .validation.report import write_json_atomic
    from .validation.report_md import write_report

    if case is not None and case not in CASES:
        raise click.ClickException(
            f"case = {case!r} is not allowed: expected one of {sorted(CASES)}"
        )
    names = [case] if case else list(CASES)
    results = []
    for name in names:
        click.echo(f"running {name} ...", err=True)
        try:
            r = run_case(name, out_dir=report_dir)
        except (InputError, SimulationError) as exc:
            raise click.ClickException(f"{name}: {exc}") from exc
        click.echo(f"  {name}: {'pass' if r.passed else 'FAIL'} in {r.wall_time_s:.1f} s", err=True)
        results.append(r)
    click.echo(format_table(results))
    if json_path:
        data = (
            results[0].to_dict()
            if case
            else {"cases": [r.to_dict() for r in results], "pass": all(r.passed for r in results)}
        )
        write_json_atomic(json_path, data)
        click.echo(f"wrote {json_path}", err=True)
    if report_dir:
        path = write_report(results, report_dir)
        click.echo(f"wrote {path}", err=True)
    failed = [r.case for r in results if not r.passed]
    if failed:
        click.echo(f"targets missed in: {', '.join(failed)}", err=True)
        sys.exit(1)


@main.command()
@click.argument("case_file", type=click.Path(dir_okay=False, exists=True))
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
@click.option("--scheduler", default=None, help="Address of an existing Dask scheduler.")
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
    from .run.sweep import parse_set, read_table
    from .run.sweep import sweep as run_sweep

    name = os.path.splitext(os.path.basename(case_file))[0]
    out_dir = out_dir or os.path.join("out", f"sweep-{name}")
    try:
        settings = dict(parse_set(s) for s in sets)
        rows = read_table(table) if table else None
        results = run_sweep(
            case_file,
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
    failed = [r for r in results if r.get("status") == "failed"]
    click.echo(f"{len(results)} runs, {len(failed)} failed: {out_dir}/results.csv")


if __name__ == "__main__":  # pragma: no cover
    main()
