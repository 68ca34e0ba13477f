"""Render generated/ as text (C, headers, registry, manifest) and write it.

Everything is produced in memory first, so ``--check`` and the tests only
compare strings. The output is deterministic: sorted keys, LF endings, no
timestamps, no absolute paths.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import casadi as ca

from . import export, lanes, tapes
from .derive import CODEGEN_OPTIONS, FUNCTION_OPTIONS, derive
from .models.spec import ModelSpec

ROOT = Path(__file__).resolve().parent.parent
GENERATED = ROOT / "generated"
SCHEMA = 1
REGISTRY = "scarapid_registry.c"


def sha256(data: str | bytes) -> str:
    if isinstance(data, str):
        data = data.encode()
    return hashlib.sha256(data).hexdigest()


def _codegen_sources() -> dict[str, str]:
    files = sorted(p for p in (ROOT / "codegen").rglob("*.py") if "__pycache__" not in p.parts)
    return {p.relative_to(ROOT).as_posix(): sha256(p.read_bytes()) for p in files}


def _render_c(model: ModelSpec, functions) -> dict[str, str]:
    cg = ca.CodeGenerator(f"{model.name}.c", dict(CODEGEN_OPTIONS))
    for g in functions.values():
        cg.add(g.function)
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(tmp + os.sep)
        return {name: (Path(tmp) / name).read_text() for name in (f"{model.name}.c", f"{model.name}.h")}


def _shapes(f: ca.Function, inputs: bool) -> list[list[int]]:
    n = f.n_in() if inputs else f.n_out()
    size = f.size_in if inputs else f.size_out
    return [list(size(i)) for i in range(n)]


def _render_registry(derived: dict[str, dict]) -> str:
    lines = [
        "/* Table of every generated function, written by `python -m codegen`. Do not edit. */",
        '#include "registry.h"',
    ]
    lines += [f'#include "{m}.h"' for m in derived]
    entries = []
    for functions in derived.values():
        for name, g in functions.items():
            f = g.function
            shp_in = ", ".join(f"{r}, {c}" for r, c in _shapes(f, True))
            shp_out = ", ".join(f"{r}, {c}" for r, c in _shapes(f, False))
            lines.append(f"static const int {name}_shape_in[] = {{{shp_in}}};")
            lines.append(f"static const int {name}_shape_out[] = {{{shp_out}}};")
            entries.append(
                f'  {{"{name}", {name}, {name}_work, {f.n_in()}, {f.n_out()}, {name}_shape_in, {name}_shape_out}},'
            )
    lines.append("const scarapid_fn scarapid_functions[] = {")
    lines += entries
    lines.append("};")
    lines.append(f"const int scarapid_n_functions = {len(entries)};")
    return "\n".join(lines) + "\n"


def _function_entry(g) -> dict:
    f = g.function
    return {
        "doc": g.doc,
        "inputs": [{"name": n, "shape": s} for n, s in zip(f.name_in(), _shapes(f, True))],
        "outputs": [{"name": n, "shape": s} for n, s in zip(f.name_out(), _shapes(f, False))],
        "params": list(g.params),
        "serialized_sha256": sha256(f.serialize()),
        **g.meta,
    }


def _param_entry(p) -> dict:
    return {"name": p.name, "unit": p.unit, "doc": p.doc, "domain": p.domain}


def model_entry(m: ModelSpec, functions: dict) -> dict:
    """What the manifest records about model ``m`` and its derived ``functions`` (a family built at run
    time records the same for its own)."""
    return {
        "doc": m.doc,
        "source": Path(m.source).resolve().relative_to(ROOT).as_posix(),
        "source_sha256": sha256(Path(m.source).read_bytes()),
        "angles": m.angles,
        "coordinates": [{"name": n, "unit": u} for n, u in m.coordinates],
        "params": [_param_entry(p) for p in m.params],
        "extra_params": [_param_entry(p) for p in m.extra_params],
        "presets": m.presets,
        "conventions": list(m.presets),
        "derived": {
            preset: [{"name": d.name, "factor": d.factor, "of": list(d.of), "doc": d.doc} for d in rules]
            for preset, rules in m.derived.items()
        },
        "functions": {n: _function_entry(g) for n, g in functions.items()},
    }


def manifest_digest(manifest: dict) -> str:
    body = {k: v for k, v in manifest.items() if k != "digest"}
    return sha256(json.dumps(body, sort_keys=True, separators=(",", ":")))


def render(models: tuple[ModelSpec, ...] | None = None) -> dict[str, str]:
    """All files of generated/, as {file name: text}."""
    if models is None:
        from .models import MODELS

        models = MODELS
    derived = {m.name: derive(m) for m in models}
    files: dict[str, str] = {}
    manifest_models = {}
    for m in models:
        files.update(_render_c(m, derived[m.name]))
        manifest_models[m.name] = model_entry(m, derived[m.name])
    files[REGISTRY] = _render_registry(derived)
    files.update(lanes.render(derived))
    files.update(tapes.render(derived))
    export_files, export_section = export.render(derived, sha256, models)
    files.update(export_files)
    manifest = {
        "schema": SCHEMA,
        "casadi_version": ca.__version__,
        "codegen_options": CODEGEN_OPTIONS,
        "function_options": FUNCTION_OPTIONS,
        "codegen_sources": _codegen_sources(),
        "models": manifest_models,
        "lanes": lanes.manifest_entry(),
        "export": export_section,
        "outputs": {name: sha256(text) for name, text in sorted(files.items())},
    }
    manifest["digest"] = manifest_digest(manifest)
    files["MANIFEST.json"] = json.dumps(manifest, sort_keys=True, indent=1) + "\n"
    return files


def write_if_changed(path: Path, text: str) -> bool:
    """Atomically replace ``path`` with ``text`` if it differs; True if written."""
    if path.exists() and path.read_text() == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    os.chmod(tmp, 0o644)
    with os.fdopen(fd, "w", newline="\n") as fh:
        fh.write(text)
    os.replace(tmp, path)
    return True


def stale(files: dict[str, str], directory: Path = GENERATED) -> list[str]:
    """Names of files in ``directory`` (and its subdirectories) that differ from, lack, or are not in ``files``."""
    bad = [n for n, t in sorted(files.items()) if not (directory / n).exists() or (directory / n).read_text() != t]
    if directory.exists():
        present = sorted(p.relative_to(directory).as_posix() for p in directory.rglob("*") if p.is_file())
        bad += [n for n in present if n not in files]
    return bad
