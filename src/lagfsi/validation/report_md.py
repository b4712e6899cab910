"""The validation report: Markdown, and the same rendered as an HTML page (markdown-it-py:
tables as tables, the PNG plots inline), with the table of every case and the plots the cases
drew, the paper's own figures beside ours where it gives them."""

from __future__ import annotations

import html
import os

from markdown_it import MarkdownIt

from ..io import write_text_atomic
from .report import CaseResult, format_table

#: The page around the rendered report: readable tables, pictures no wider than the page.
PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>
body {{ font-family: sans-serif; max-width: 75em; margin: 2em auto; padding: 0 1em; }}
table {{ border-collapse: collapse; margin: 1em 0; font-size: 0.85em; }}
th, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; }}
th {{ background: #eee; }}
img {{ max-width: 100%; }}
code {{ background: #f4f4f4; }}
</style></head>
<body>
{body}</body></html>
"""


def to_html(md: str, title: str = "lagfsi validation report") -> str:
    """The Markdown ``md`` as a whole HTML page (CommonMark with tables; raw HTML escaped)."""
    body = MarkdownIt("commonmark", {"html": False}).enable("table").render(md)
    return PAGE.format(title=html.escape(title), body=body)


def write_report(results: list[CaseResult], folder: str, summary: str | None = None) -> str:
    """Write ``report.md`` and ``report.html`` into ``folder`` (``summary``: the summary
    picture's path, shown first); returns the Markdown path."""
    os.makedirs(folder, exist_ok=True)
    parts = [
        "# lagfsi validation report",
        "",
        "Every quantity is compared with its analytical reference (docs/validation.md in the "
        "lagfsi repository); 'info' rows are reported, not judged. Rows named `paper.*` hold "
        "the seed paper's own figures against the correct reference.",
        "",
    ]
    if summary is not None:
        parts += [f"![summary]({os.path.relpath(summary, folder)})", ""]
    parts += [
        "| case | pass | wall time [s] |",
        "|---|---|---|",
    ]
    parts += [
        f"| {r.case} | {'yes' if r.passed else '**NO**'} | {r.wall_time_s:.1f} |" for r in results
    ]
    for r in results:
        parts += ["", f"## {r.case}", "", format_table([r]), ""]
        notes = [f"- `{k}`: {q.note}" for k, q in r.quantities.items() if q.note]
        parts += notes
        for fig in r.figures:
            rel = os.path.relpath(fig, folder)
            parts += ["", f"![{r.case}]({rel})"]
    md = "\n".join(parts) + "\n"
    path = os.path.join(folder, "report.md")
    write_text_atomic(path, md)
    write_text_atomic(os.path.join(folder, "report.html"), to_html(md))
    return path


def write_results(results: list[CaseResult], path: str) -> str:
    """Write the full results table of a validation run to ``path`` (Markdown, no pictures:
    ``docs/results.md`` is this file of the last complete run); returns the path."""
    import datetime
    import platform

    judged = [q for r in results for q in r.quantities.values() if q.tolerance is not None]
    missed = [r.case for r in results if not r.passed]
    total = sum(r.wall_time_s for r in results)
    parts = [
        "# Validation results",
        "",
        f"*Written by `lagfsi validate --full --results {path}` on "
        f"{datetime.date.today().isoformat()} ({platform.machine()}, {os.cpu_count()} cores): "
        f"{len(results)} cases in {total / 60:.1f} minutes. The references, and how to read "
        "each row, are in docs/validation.md.*",
        "",
        f"{sum(bool(q.passed) for q in judged)} of {len(judged)} judged quantities pass"
        + (
            f"; targets missed in: {', '.join(missed)} (docs/validation.md says why)."
            if missed
            else "."
        ),
        "",
        "| case | pass | wall time [s] |",
        "|---|---|---|",
    ]
    parts += [
        f"| {r.case} | {'yes' if r.passed else '**NO**'} | {r.wall_time_s:.1f} |" for r in results
    ]
    parts += ["", format_table(results), ""]
    write_text_atomic(path, "\n".join(parts))
    return path
