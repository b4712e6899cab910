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


def test_validate_writes_the_report_its_picture_and_the_results_table(tmp_path):
    report, table = tmp_path / "report", tmp_path / "results.md"
    res = CliRunner().invoke(
        main, ["validate", "shear", "--report", str(report), "--results", str(table)]
    )
    assert res.exit_code == 0, res.output
    assert (report / "summary.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "![summary](summary.png)" in (report / "report.md").read_text()
    text = table.read_text()
    assert "1 of 1 judged quantities pass" in text and "| shear | tau |" in text


def test_the_quick_start_is_a_few_fast_cases_and_full_all_but_the_long_ones():
    from lagfsi.validation import CASES, LONG, QUICK

    assert set(QUICK) < set(CASES) and len(QUICK) <= 5
    assert set(LONG) < set(CASES) and not set(LONG) & set(QUICK)
    res = CliRunner().invoke(main, ["validate", "shear", "--full"])
    assert res.exit_code != 0 and "--full" in res.output


def test_builtin_cases_run_by_name_and_are_listed(tmp_path):
    from lagfsi.validation import cases

    res = CliRunner().invoke(main, ["cases", "--copy", str(tmp_path / "mine")])
    assert res.exit_code == 0, res.output
    for name in cases.names():
        assert name in res.output and (tmp_path / "mine" / f"{name}.toml").is_file()
    res = CliRunner().invoke(main, ["run", "shear", "--out", str(tmp_path / "out"), "--quiet"])
    assert res.exit_code == 0, res.output
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["status"] == "converged"
    res = CliRunner().invoke(main, ["run", "no_such_case"])
    assert res.exit_code != 0 and "no_such_case" in res.output and "shear" in res.output


def test_ctrl_c_on_validate_keeps_the_report_of_the_finished_cases(tmp_path, monkeypatch):
    import lagfsi.validation as validation

    real = validation.run_case

    def second_is_interrupted(name, out_dir=None):
        if name == "shear":
            raise KeyboardInterrupt
        return real(name, out_dir=out_dir)

    monkeypatch.setattr(validation, "run_case", second_is_interrupted)
    monkeypatch.setattr(validation, "QUICK", ("patch", "shear", "tension"))
    res = CliRunner().invoke(main, ["validate", "--report", str(tmp_path)])
    assert res.exit_code == 130, res.output
    assert "interrupted: reporting the 1 case(s) finished" in res.output
    report = (tmp_path / "report.md").read_text()
    assert "## patch" in report and "## shear" not in report
