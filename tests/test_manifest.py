"""generated/ is deterministic, current, untampered, and matches the installed build."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import scarapid
from codegen import emit

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"


@pytest.fixture(scope="module")
def rendered():
    return emit.render()


@pytest.mark.codegen
def test_render_is_deterministic(rendered):
    assert emit.render() == rendered


@pytest.mark.codegen
def test_generated_is_current(rendered):
    assert emit.stale(rendered) == []


def test_output_hashes_match_files_on_disk():
    """Catches hand edits of generated/ (needs no CasADi)."""
    manifest = json.loads((GENERATED / "MANIFEST.json").read_text())
    for name, digest in manifest["outputs"].items():
        assert emit.sha256((GENERATED / name).read_bytes()) == digest, name
    assert manifest["digest"] == emit.manifest_digest(manifest)


@pytest.mark.codegen
def test_manifest_records_its_inputs(rendered):
    manifest = json.loads(rendered["MANIFEST.json"])
    import casadi

    assert manifest["casadi_version"] == casadi.__version__
    assert set(manifest["codegen_sources"]) == {
        p.relative_to(ROOT).as_posix() for p in (ROOT / "codegen").rglob("*.py") if "__pycache__" not in p.parts
    }
    text = rendered["MANIFEST.json"]
    assert str(ROOT) not in text and "\r" not in text
    for model in manifest["models"].values():
        for f in model["functions"].values():
            assert f["inputs"][-1]["name"] == "p" and len(f["params"]) == f["inputs"][-1]["shape"][0]


@pytest.mark.codegen
def test_check_detects_tampered_missing_and_extra_files(rendered, tmp_path):
    copy = tmp_path / "generated"
    shutil.copytree(GENERATED, copy)
    assert emit.stale(rendered, copy) == []
    c_file = copy / "zhang.c"
    c_file.write_text(c_file.read_text().replace("casadi_real", "casadi_real ", 1))
    (copy / "ngamsom.h").unlink()
    (copy / "stray.c").write_text("int x;\n")
    assert emit.stale(rendered, copy) == ["ngamsom.h", "zhang.c", "stray.c"]


@pytest.mark.codegen
def test_check_detects_a_stale_derivation(rendered, monkeypatch):
    """Changing a model (here a preset value) changes the rendered manifest, so --check fails."""
    from codegen.models import ngamsom

    monkeypatch.setitem(ngamsom.MODEL.presets["default"], "m1", 2.62)
    changed = emit.render()
    assert changed["MANIFEST.json"] != rendered["MANIFEST.json"]
    assert "MANIFEST.json" in emit.stale(changed)


@pytest.mark.codegen
def test_cli_check_exit_codes(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "codegen", "--check"], cwd=ROOT, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    # a copy of the tree with one generated file edited: --check fails with 1 and names the file
    for d in ("codegen", "generated"):
        shutil.copytree(ROOT / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    c_file = tmp_path / "generated" / "zhang.c"
    c_file.write_text(c_file.read_text().replace("casadi_real", "casadi_real ", 1))
    bad = subprocess.run([sys.executable, "-m", "codegen", "--check"], cwd=tmp_path, capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert bad.returncode == 1, bad.stderr
    assert "generated/zhang.c" in bad.stderr and "stale" in bad.stderr


def _configure(src: Path, build: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["cmake", "-S", str(src), "-B", str(build), f"-DPython_EXECUTABLE={sys.executable}"],
        capture_output=True, text=True, env={k: v for k, v in os.environ.items() if k != "LD_PRELOAD"},
    )


@pytest.mark.slow
def test_build_refuses_a_tampered_generated_source(tmp_path):
    """CMake hashes every generated file it compiles and stops on one that differs from the manifest."""
    if shutil.which("cmake") is None:
        pytest.skip("needs cmake")
    src = tmp_path / "src"
    src.mkdir()
    for d in ("generated", "src"):
        shutil.copytree(ROOT / d, src / d, ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    shutil.copy(ROOT / "CMakeLists.txt", src)
    clean = _configure(src, tmp_path / "build-clean")
    assert clean.returncode == 0, clean.stderr
    c_file = src / "generated" / "zhang.c"
    c_file.write_text(c_file.read_text().replace("casadi_real a0", "casadi_real  a0", 1))
    tampered = _configure(src, tmp_path / "build-tampered")
    assert tampered.returncode != 0
    assert "generated/zhang.c has sha256" in tampered.stderr and "MANIFEST.json records" in tampered.stderr
    (src / "generated" / "stray.hpp").write_text("// not generated\n")
    c_file.write_text((ROOT / "generated" / "zhang.c").read_text())
    extra = _configure(src, tmp_path / "build-extra")
    assert extra.returncode != 0 and "generated/stray.hpp is not recorded" in extra.stderr


def test_import_checks_the_hashes_compiled_into_the_module():
    """The module carries the sha256 of each generated file it was compiled from: the shipped outputs."""
    compiled = scarapid._build.core.source_hashes()
    assert compiled == scarapid.manifest()["outputs"]


def test_installed_build_matches_repository_manifest():
    shipped = scarapid.manifest()
    repo = json.loads((GENERATED / "MANIFEST.json").read_text())
    assert shipped["digest"] == repo["digest"] == scarapid.DIGEST


def test_import_refuses_a_mismatched_manifest(tmp_path):
    """A package whose shipped manifest differs from the compiled digest fails at its first compiled call.

    ``import scarapid`` loads no compiled code (the command line starts without it); the check runs
    when the extension is first loaded, by any entry point.
    """
    pkg = Path(scarapid.__file__).parent
    fake = tmp_path / "scarapid"
    shutil.copytree(pkg, fake, ignore=shutil.ignore_patterns("__pycache__"))
    manifest = json.loads((fake / "MANIFEST.json").read_text())
    manifest["digest"] = "0" * 64
    (fake / "MANIFEST.json").write_text(json.dumps(manifest))
    proc = subprocess.run(
        [sys.executable, "-c", "import scarapid; scarapid.model('zhang')"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(tmp_path)},
    )
    assert proc.returncode != 0
    assert "StaleBuildError" in proc.stderr and "rebuild" in proc.stderr
    with pytest.raises(scarapid.StaleBuildError, match="rebuild"):
        scarapid._build.load_core(expected_digest="f" * 64)
