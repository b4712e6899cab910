"""Command line: ``lagfsi validate [CASE] [--json PATH]``. A thin layer over the Python API
(:mod:`lagfsi.validation`); everything here can be done from Python."""

from __future__ import annotations

import sys

import click

from .errors import InputError, SimulationError
from .validation import CASES, format_table, run_case
from .validation.report import write_json_atomic


@click.group()
@click.version_option(package_name="lagfsi")
def main() -> None:
    """lagfsi: meshless Lagrangian particle mechanics for solids, fluids and FSI."""


@main.command()
@click.argument("case", required=False, type=click.Choice(sorted(CASES)))
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False, writable=True),
    help="Write the result(s) as JSON to this file (atomically).",
)
def validate(case: str | None, json_path: str | None) -> None:
    """Run a built-in validation CASE (all of them if none is named) and print the table.

    Exits with status 1 if any quantity misses its target.
    """
    names = [case] if case else list(CASES)
    results = []
    for name in names:
        click.echo(f"running {name} ...", err=True)
        try:
            r = run_case(name)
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
    failed = [r.case for r in results if not r.passed]
    if failed:
        click.echo(f"targets missed in: {', '.join(failed)}", err=True)
        sys.exit(1)


if __name__ == "__main__":  # pragma: no cover
    main()
