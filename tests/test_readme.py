"""The README's Python examples run, and the first prints what it says."""

import pathlib
import re

BLOCKS = re.findall(
    r"```python\n(.*?)```", (pathlib.Path(__file__).parents[1] / "README.md").read_text(), re.S
)


def test_readme_solid_example_runs(capsys):
    exec(compile(BLOCKS[0], "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert abs(float(printed[-2]) - 1.0) < 1e-4


def test_readme_fluid_example_runs():
    env: dict = {}
    exec(compile(BLOCKS[1], "README.md", "exec"), env)
    f = env["f"]
    assert f["x"].shape[0] > 0 and (f["x"][:, 0].max() > 0.1)  # the column has started to spread


def test_readme_fsi_example_runs(capsys):
    exec(compile(BLOCKS[2], "README.md", "exec"), {})
    p = float(capsys.readouterr().out.splitlines()[-1])
    assert abs(p / 9.1355e6 - 1) < 0.02  # docs/validation.md §5, plane strain at 10 MPa
