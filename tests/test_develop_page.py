"""The contributor's page (docs/develop.md) lists the files each change touches, and the lists are true.

Each "How to add ..." section lists the hand-written files between ``<!-- files: NAME -->`` markers.
The checks below find where the code actually keeps each concept (the component families'
registries, the manifest, the compiled core's methods, the study modules) and fail when a list
names a file that does not hold it, misses one that does, or grows past the target of the
restructuring (a controller in at most 3 files, a reference in 4, a study in 2).
"""

from __future__ import annotations

import ast
import importlib
import inspect
import re
from pathlib import Path

import pytest

import scarapid
from scarapid._build import core, manifest
from scarapid.scenario import format as _format  # noqa: F401 - the kinds register with their families
from scarapid.scenario.base import Controller, Reference
from scarapid.scenario.loops import closed_loops

simulate = importlib.import_module("scarapid.simulate")  # the module (scarapid.simulate is also a function)

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "develop.md"
TARGETS = {"controller": 3, "reference": 4, "study": 2, "integrator": 4, "arm-parameter": 1}


def listed(name: str) -> list[str]:
    """The files listed in the page's section ``name``, in order."""
    text = PAGE.read_text()
    start = text.index(f"<!-- files: {name} -->")
    block = text[start : text.index("<!-- /files -->", start)]
    return re.findall(r"^- `([^`]+)`:", block, flags=re.M)


def source_of(obj: object) -> str:
    """The file in ``src/`` that defines a class or a module (the package may be installed elsewhere)."""
    module = inspect.getmodule(obj)
    assert module is not None and module.__file__ is not None
    return module.__name__.replace(".", "/") + ("/__init__.py" if module.__file__.endswith("__init__.py") else ".py")


def generated_names(path: str, *, shipped: bool | None = None) -> set[str]:
    """The ``name = "..."`` of every class in a codegen model module (read as text: no CasADi needed);
    ``shipped``: only the classes generated ahead of time (True) or only those with ``shipped = False``."""
    tree = ast.parse((ROOT / path).read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ClassDef):
            values = {t.id: stmt.value.value for stmt in node.body if isinstance(stmt, ast.Assign)
                      and isinstance(stmt.value, ast.Constant) for t in stmt.targets if isinstance(t, ast.Name)}
            if "name" in values and shipped in (None, values.get("shipped", True)):
                out.add(values["name"])
    return out


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_every_listed_file_exists_and_the_list_meets_its_target(name):
    files = listed(name)
    assert files, f"section {name!r} lists no files"
    assert len(files) <= TARGETS[name], f"adding a {name} touches {len(files)} files: {files}"
    for f in files:
        path = ROOT / f.replace("<name>", "sampling")
        assert path.is_file(), f"{f} (section {name!r}) does not exist"


def test_the_controller_list_is_where_controllers_live():
    files = listed("controller")
    kinds = Controller.kinds()
    generated = generated_names("codegen/models/controllers.py")
    in_manifest = {key[2] for key in closed_loops() if key[0] in manifest()["models"]}  # (shipped ones)
    shipped = generated_names("codegen/models/controllers.py", shipped=True)
    assert set(kinds) == generated and in_manifest == shipped, (set(kinds), generated, in_manifest, shipped)
    assert "codegen/models/controllers.py" in files
    for cls in kinds.values():
        assert "src/" + source_of(cls) in files, f"{cls.__name__} is defined outside the listed files"


def test_the_reference_list_is_where_references_live():
    files = listed("reference")
    kinds = Reference.kinds()
    # (less the exported step's reference input, which is no scenario kind: codegen's InputReference)
    generated = generated_names("codegen/models/references.py") - {"input"}
    in_manifest = {key[1] for key in closed_loops() if key[0] in manifest()["models"]}  # (shipped ones)
    shipped = generated_names("codegen/models/references.py", shipped=True)
    runs_on = {r for cls in kinds.values() for r in getattr(cls, "generated_references", (cls.generated_reference,))}
    assert runs_on == generated and in_manifest == shipped
    assert "codegen/models/references.py" in files
    for cls in kinds.values():
        assert "src/" + source_of(cls) in files, f"{cls.__name__} is defined outside the listed files"
    lspb = scarapid.load_scenario("zhang").reference.path()
    assert "src/" + source_of(type(lspb)) in files  # the Cartesian path of a Cartesian reference


def test_the_integrator_list_is_where_integrators_live():
    files = listed("integrator")
    members = {m for m in dir(core.Method) if m.isupper()}
    assert {m.lower() for m in members} == set(simulate.METHODS)
    assert {m.code.name for m in simulate.METHODS.values()} == members
    assert "src/" + source_of(simulate) in files
    for f in files:
        if f.startswith("src/cpp/"):
            text = (ROOT / f).read_text()
            missing = [m for m in members if m not in text]
            assert not missing, f"{f} does not name the methods {missing}"


def test_the_study_list_is_where_studies_live():
    files = listed("study")
    assert files == ["src/scarapid/studies/<name>.py", "src/scarapid/studies/cli.py"]
    cli = (ROOT / "src/scarapid/studies/cli.py").read_text()
    studies = [p.stem for p in (ROOT / "src/scarapid/studies").glob("*.py") if p.stem not in ("__init__", "cli")]
    assert studies, "no study module"
    for stem in studies:
        assert f"scarapid.studies.{stem}" in cli, f"the study {stem} has no subcommand in studies/cli.py"


def test_the_arm_parameter_list_is_where_arm_parameters_live():
    (path,) = listed("arm-parameter")
    declared = set(re.findall(r'Param\("([A-Za-z_][A-Za-z0-9_]*)"', (ROOT / path).read_text()))
    for model, entry in manifest()["models"].items():
        names = {p["name"] for p in entry["params"]}
        assert names <= declared, f"{model} has parameters declared outside {path}: {names - declared}"
