"""Case files: every built-in one loads; bad input names the field, the value, what is allowed."""

import copy
import pathlib
import tomllib

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.errors import InputError
from lagfsi.validation.cases import CASES_DIR

CASE_FILES = sorted(CASES_DIR.glob("*.toml"))
BASE = tomllib.loads((CASES_DIR / "shear.toml").read_text())


def test_there_is_a_case_file_for_every_solid_validation_case():
    names = {p.stem for p in CASE_FILES}
    assert {"tension", "compression", "shear", "patch"} <= names


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
def test_builtin_case_files_build(path):
    case = Case.load(path)
    built = case.build()
    if case.physics == "fsi":  # a CoupledSimulation of a solid and a fluid model
        assert built.solid.model.n > 0 and built.fluid.n_fluid > 0
    else:
        assert built.n > 0


def _edit(**changes):
    d = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        node = d
        keys = dotted.split("__")
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node[k]
        last = keys[-1]
        if value is KeyError:
            del node[last]
        else:
            node[int(last) if last.isdigit() else last] = value
    return d


@pytest.mark.parametrize(
    "changes,field",
    [
        (dict(simulation__dx=-0.01), "simulation.dx"),
        (dict(simulation__dx="small"), "simulation.dx"),
        (dict(simulation__dx=float("nan")), "simulation.dx"),
        (dict(simulation__dim=4), "simulation.dim"),
        (dict(simulation__speed=3), "simulation.speed"),
        (dict(simulation__dim=KeyError), "simulation.dim"),
        (dict(materials__steel__nu=0.5), "materials.steel.nu"),
        (dict(materials__steel__E=0), "materials.steel.E"),
        (
            dict(bodies__0__shape={"type": "disk", "centre": [0, 0, 0], "radus": 1.0}),
            "bodies[0].shape",
        ),
        (dict(bodies__0__shape={"type": "blob"}), "bodies[0].shape"),
        (dict(bodies__0__material="unobtainium"), "bodies[0].material"),
        (dict(conditions__0__region="nowhere"), "conditions[0].region"),
        (dict(conditions__0__type="glue"), "conditions[0].type"),
        (dict(regions__0__axis=7), "regions[0].axis"),
        (dict(output__reactions=["nowhere"]), "output.reactions"),
    ],
)
def test_bad_case_names_the_field(changes, field):
    with pytest.raises(InputError) as exc:
        Case.from_dict(_edit(**changes)).build()
    assert field in exc.value.field, str(exc.value)
    assert "expected" in str(exc.value)


def test_region_selecting_nothing_in_a_case():
    d = _edit(regions__0={"name": "bottom", "type": "box", "lower": [5, 5, 5], "upper": [6, 6, 6]})
    with pytest.raises(InputError, match="bottom"):
        Case.from_dict(d).build()


def test_toml_syntax_error_and_missing_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("[simulation\ndim = 3")
    with pytest.raises(InputError, match="valid TOML"):
        Case.load(p)
    with pytest.raises(InputError, match="readable"):
        Case.load(tmp_path / "missing.toml")


def test_shapes_from_case_match_the_api(tmp_path):
    pts = np.array([[0.0, 0.0], [0.01, 0.0], [0.0, 0.01], [0.01, 0.01]])
    np.savetxt(tmp_path / "pts.csv", pts, delimiter=",")
    d = {
        "simulation": {"dim": 2, "dx": 0.01},
        "materials": {"m": {"E": 1e9, "nu": 0.3, "rho": 1000}},
        "bodies": [
            {
                "name": "ring",
                "material": "m",
                "shape": {
                    "type": "difference",
                    "base": {"type": "disk", "centre": [0.5, 0.5], "radius": 0.2},
                    "minus": [{"type": "disk", "centre": [0.5, 0.5], "radius": 0.1}],
                },
            },
            {
                "name": "tri",
                "material": "m",
                "shape": {"type": "polygon", "vertices": [[1, 0], [1.2, 0], [1, 0.2]]},
            },
            {"name": "pts", "material": "m", "shape": {"type": "points", "file": "pts.csv"}},
        ],
    }
    model = Case.from_dict(d, tmp_path).build()
    ring = np.sum(model.body_of == 0)
    assert abs(ring - np.pi * (0.2**2 - 0.1**2) / 0.01**2) < 0.03 * ring
    assert np.sum(model.body_of == 2) == 4
    assert pathlib.Path(tmp_path / "pts.csv").exists()


def test_a_typo_is_named_first_with_the_closest_key_and_booleans_are_strict():
    import pytest as _pytest

    from lagfsi.errors import InputError as _Err

    d = copy.deepcopy(BASE)
    d["simulation"]["dxx"] = d["simulation"].pop("dx")  # the typo hides the required dx
    with _pytest.raises(_Err) as exc:
        Case.from_dict(d)
    assert exc.value.field == "case.simulation.dxx" and "did you mean 'dx'" in str(exc.value)
    d = copy.deepcopy(BASE)
    d["output"] = {"vtk": "no"}
    with _pytest.raises(_Err) as exc:
        Case.from_dict(d)
    assert exc.value.field == "case.output.vtk" and "true or false" in str(exc.value)


def test_a_solid_case_with_both_steps_and_end_time_is_refused():
    import pytest as _pytest

    from lagfsi.errors import InputError as _Err

    d = copy.deepcopy(BASE)
    d["simulation"].update(mode="dynamic", steps=10, end_time=1.0)  # it used to use steps
    with _pytest.raises(_Err) as exc:
        Case.from_dict(d)
    assert exc.value.field == "case.simulation.end_time" and "not both" in str(exc.value)
