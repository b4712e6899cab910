"""The case-file reference (docs/case-files.md) is what the options classes generate."""

import pathlib

from lagfsi.case.reference import reference

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "case-files.md"


def test_docs_case_file_reference_is_up_to_date():
    assert DOC.read_text() == reference(), (
        "docs/case-files.md is stale: regenerate it with "
        "`python -m lagfsi.case.reference > docs/case-files.md`"
    )


def test_reference_lists_every_option_of_the_physics():
    from dataclasses import fields

    from lagfsi.fluid import Fluid, FluidOptions
    from lagfsi.fsi import CouplingOptions
    from lagfsi.solid import ElasticSolid, RigidContact, SolidOptions

    text = reference()
    for cls in (SolidOptions, ElasticSolid, RigidContact, Fluid, FluidOptions, CouplingOptions):
        for f in fields(cls):
            if f.name != "name":
                assert f"| `{f.name}` |" in text, (cls.__name__, f.name)
