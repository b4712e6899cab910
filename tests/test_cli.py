import json
import subprocess
import sys

from click.testing import CliRunner

from lagfsi.cli import main


def test_validate_one_case_writes_json(tmp_path):
    out = tmp_path / "shear.json"
    res = CliRunner().invoke(main, ["validate", "shear", "--json", str(out)])
    assert res.exit_code == 0, res.output
    data = json.loads(out.read_text())
    assert data["case"] == "shear" and data["quantities"]["tau"]["pass"] is True
    assert "| shear | tau |" in res.output


def test_unknown_case_is_a_clear_error():
    res = CliRunner().invoke(main, ["validate", "hertz9"])
    assert res.exit_code != 0 and "hertz9" in res.output


def test_console_script_is_installed():
    res = subprocess.run(
        [sys.executable, "-m", "lagfsi.cli", "--help"], capture_output=True, text=True
    )
    assert res.returncode == 0 and "validate" in res.stdout
