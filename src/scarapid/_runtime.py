"""Families compiled on demand: derived by CasADi, compiled by the system compiler, cached.

A :class:`Family` names a derivation of the codegen package (``scarapid._codegen`` in a wheel,
``codegen/`` in a source checkout) and the functions of it to keep. :func:`build` makes them callable
through the same entry points as the shipped ones (``scarapid.evaluate``, ``simulate``,
``simulate_batch``): from the cache when an intact entry of the family's key is there, else derived,
compiled into one shared module (the scalar table and the host's widest one, from the engine's own
sources), checked against CasADi and only then entered into the cache.

- The key is the sha256 of the derivation inputs (the family), the codegen and engine sources, the
  scarapid version and the compiler with its flags (and the core's layout and C++ ABI).
- The cache lives in ``SCARAPID_CACHE``, else the user cache directory (XDG rules: ``$XDG_CACHE_HOME``
  or ``~/.cache``; ``~/Library/Caches`` on macOS; ``%LOCALAPPDATA%`` on Windows), one directory per key.
- A build runs in a temporary directory renamed into place only when complete, under a file lock per
  key, so two processes that need one key build it once and an interrupted build leaves no entry.
- Before an entry enters the cache every kernel of it (the stiff companions too) is compared with its
  CasADi function at 200 random points on every table, within 1e-12 relative or 2e-13 of the output's
  scale (as the shipped kernels are tested), inside the function's physical domain (points at a
  discontinuity of the function, where it is too ill-conditioned to tell, or where only the lane kernel
  is not finite, are left out: see ``_check``); the sha256
  of every file is recorded and checked on every load, and an entry that fails is rebuilt, never used.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from scarapid import _build
from scarapid._build import core
from scarapid._optional import require
from scarapid._typing import FloatArray, JSONDict
from scarapid._version import __version__
from scarapid.errors import BuildError, ParameterError

#: version of the cache entries' layout (entry.json)
SCHEMA = 1
ENTRY = "entry.json"
#: random points per kernel of the check, and its tolerances (those of the shipped kernels' agreement test)
CHECK_POINTS = 200
CHECK_RTOL = 1e-12
CHECK_SCALE_TOL = 2e-13
#: the compiler's flags: those of the extension's Release build (CMakeLists.txt), for the same bits
CXX_FLAGS = ("-std=gnu++17", "-O3", "-DNDEBUG", "-fPIC", "-fvisibility=hidden", "-ffp-contract=off",
             "-fno-math-errno", "-fno-tree-loop-distribute-patterns")
#: instruction set -> its flags (as CMakeLists.txt compiles src/cpp/isa_<name>.cpp)
ISA_FLAGS: dict[str, tuple[str, ...]] = {"scalar": (), "sse2": (), "avx2": ("-mavx2",), "avx512": ("-mavx512f",)}
#: the engine's sources a module is compiled from (src/cpp, shipped as scarapid/_cpp)
ENGINE_SOURCES = ("core.hpp", "engine.hpp", "lanes.hpp", "isa_impl.hpp", "module.cpp",
                  *(f"isa_{n}.cpp" for n in ISA_FLAGS))
_LIBS = ("-lc++",) if sys.platform == "darwin" else ("-lstdc++", "-lm")
_KEY = re.compile(r"[0-9a-f]{64}")
_SHIPPED = ("zhang", "ngamsom")


@dataclass(frozen=True)
class Family:
    """A family of generated functions to build at run time.

    Attributes
    ----------
    builder : str
        ``"module:function"`` of the codegen package (e.g. ``"models.zhang:spec"``), called as
        ``function(prefix, **options)`` and returning the model (a ``ModelSpec``) whose C names start
        with ``prefix``.
    options : mapping
        Keyword arguments of the builder (JSON values).
    functions : tuple of str
        The functions to keep, by their names without the prefix (``"lspb_pid_rhs"``); each right-hand
        side brings its stiff companion. Empty: every function of the model.
    """

    builder: str
    options: Mapping[str, Any] = field(default_factory=dict)
    functions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.builder, str) or not re.fullmatch(r"[A-Za-z_][\w.]*:[A-Za-z_]\w*", self.builder):
            raise ParameterError(
                f"family builder must be 'module:function' of the codegen package, got {self.builder!r}"
            )
        if not isinstance(self.options, Mapping) or not all(isinstance(k, str) for k in self.options):
            raise ParameterError(f"family options must be a mapping of names to values, got {self.options!r}")
        try:
            json.dumps(dict(self.options), allow_nan=False)
        except (TypeError, ValueError):
            raise ParameterError(f"family options must be JSON values, got {self.options!r}") from None
        names: object = self.functions
        if isinstance(names, str) or not isinstance(names, Sequence) or not all(
            isinstance(n, str) and n for n in names
        ):
            raise ParameterError(f"family functions must be a list of names, got {names!r}")
        object.__setattr__(self, "functions", tuple(names))
        object.__setattr__(self, "options", dict(self.options))

    @classmethod
    def from_mapping(cls, table: object) -> Family:
        """The family of a mapping ``{"builder": ..., "options": {...}, "functions": [...]}`` (a TOML table)."""
        if not isinstance(table, Mapping):
            raise ParameterError(f"[family] must be a table, got {table!r}")
        unknown = sorted(set(table) - {"builder", "options", "functions"})
        if unknown:
            raise ParameterError(f"[family]: unknown key(s) {unknown}; valid: builder, options, functions")
        if "builder" not in table:
            raise ParameterError("[family]: builder is missing ('module:function' of the codegen package)")
        return cls(table["builder"], table.get("options", {}), table.get("functions", ()))

    def to_dict(self) -> JSONDict:
        """The derivation inputs, as JSON (hashed into the cache key)."""
        return {"builder": self.builder, "options": dict(self.options), "functions": sorted(self.functions)}


# ---- where things are -------------------------------------------------------------------------------
def cache_dir() -> Path:
    """The cache directory: ``SCARAPID_CACHE``, else the user cache directory's ``scarapid``."""
    env = os.environ.get("SCARAPID_CACHE")
    if env:
        return Path(env).expanduser()
    home = Path.home()
    if sys.platform == "darwin":
        base = home / "Library" / "Caches"
    elif sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local")
    else:
        xdg = os.environ.get("XDG_CACHE_HOME", "")
        base = Path(xdg) if os.path.isabs(xdg) else home / ".cache"
    return base / "scarapid"


def _package_dir() -> Path:
    return Path(_build.__file__).resolve().parent


def engine_dir() -> Path:
    """The engine's sources: ``scarapid/_cpp`` in a wheel, ``src/cpp`` in a source checkout."""
    for d in (_package_dir() / "_cpp", _package_dir().parent / "cpp"):
        if (d / "module.cpp").is_file():
            return d
    raise BuildError(f"the engine's sources (module.cpp) are not installed beside {_package_dir()}; reinstall scarapid")


def codegen_dir() -> Path:
    """The codegen package: ``scarapid/_codegen`` in a wheel, ``codegen/`` in a source checkout."""
    for d in (_package_dir() / "_codegen", _package_dir().parent.parent / "codegen"):
        if (d / "models" / "spec.py").is_file():
            return d
    raise BuildError(f"the codegen package is not installed beside {_package_dir()}; reinstall scarapid")


def _codegen() -> ModuleType:
    """The codegen package, imported (CasADi first: without it, MissingDependencyError naming the extra)."""
    require("casadi")
    d = codegen_dir()
    name = "scarapid._codegen" if d.name == "_codegen" else "codegen"
    loaded = sys.modules.get(name)
    if loaded is not None and Path(loaded.__file__ or "").resolve().parent == d.resolve():
        return loaded
    spec = importlib.util.spec_from_file_location(name, d / "__init__.py", submodule_search_locations=[str(d)])
    if spec is None or spec.loader is None:  # pragma: no cover - a file that exists always has a spec
        raise BuildError(f"cannot import the codegen package from {d}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _tree_hashes(root: Path, names: Sequence[str] | None = None) -> dict[str, str]:
    """sha256 of the files of ``root`` (``names``, or every ``.py`` below it), by relative path."""
    paths = [root / n for n in names] if names is not None else sorted(
        p for p in root.rglob("*.py") if "__pycache__" not in p.parts
    )
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() for p in paths}


# ---- the compiler ---------------------------------------------------------------------------------
def compiler() -> list[str]:
    """The compiler command: ``CC`` (a C++-capable driver: g++, clang++, gcc, clang), else ``c++``."""
    return shlex.split(os.environ.get("CC") or "c++")


def _no_compiler(cc: Sequence[str], why: str) -> BuildError:
    src = "CC" if os.environ.get("CC") else "the default c++ (CC is not set)"
    return BuildError(f"no C++ compiler to build the family: {' '.join(cc)!r} from {src} {why}; "
                      "set CC to a C++ compiler (e.g. CC=g++ or CC=clang++)")


def _compiler_version(cc: Sequence[str]) -> str:
    if not cc or shutil.which(cc[0]) is None:
        raise _no_compiler(cc, "was not found")
    try:
        proc = subprocess.run([*cc, "--version"], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise _no_compiler(cc, f"does not run ({exc})") from None
    if proc.returncode != 0:
        raise _no_compiler(cc, f"does not run (--version: exit {proc.returncode})")
    return proc.stdout.strip()


@dataclass(frozen=True)
class Toolchain:
    """The compiler, its version and the flags of one build: all of it is part of the cache key."""

    command: tuple[str, ...]
    version: str
    isa: str  # the widest table of this CPU (the core's choice), compiled with the scalar one
    flags: tuple[str, ...]
    abi: str  # the core's module_abi()

    @classmethod
    def host(cls) -> Toolchain:
        cc = compiler()
        version = _compiler_version(cc)
        isa = str(core.isas()[-1])
        abi = str(core.module_abi())
        flags = list(CXX_FLAGS)
        m = re.search(r"libstdc\+\+ cxx11=(\d)", abi)
        if m:  # the C++ library's string ABI of the core, whatever this compiler's default
            flags.append(f"-D_GLIBCXX_USE_CXX11_ABI={m.group(1)}")
        return cls(tuple(cc), version, isa, tuple(flags), abi)

    def to_dict(self) -> JSONDict:
        return {"command": list(self.command), "version": self.version, "isa": self.isa,
                "isa_flags": list(ISA_FLAGS[self.isa]), "flags": list(self.flags), "libs": list(_LIBS),
                "abi": self.abi}


def key_inputs(family: Family, tools: Toolchain | None = None) -> JSONDict:
    """Everything the cache key hashes: the family, the codegen and engine sources, version, compiler."""
    tools = tools or Toolchain.host()
    return {
        "schema": SCHEMA,
        "family": family.to_dict(),
        "codegen_sources": _tree_hashes(codegen_dir()),
        "engine_sources": _tree_hashes(engine_dir(), ENGINE_SOURCES),
        "scarapid_version": __version__,
        "compiler": tools.to_dict(),
    }


def _digest(data: object) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def cache_key(family: Family) -> str:
    """The sha256 that names the family's cache entry on this host."""
    return _digest(key_inputs(family))


# ---- the cache --------------------------------------------------------------------------------------
@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    """An exclusive lock of ``path`` (created if needed) for the block; waits for another holder."""
    try:
        import fcntl  # POSIX: the lock of a build
    except ImportError:  # pragma: no cover - Windows
        raise BuildError("building a family at run time needs a POSIX system (file locks)") from None
    path.parent.mkdir(parents=True, exist_ok=True)
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            try:
                same = os.fstat(fd).st_ino == os.stat(path).st_ino  # not removed by `cache clear` meanwhile
            except FileNotFoundError:
                same = False
            if same:
                yield
                return
        finally:
            os.close(fd)  # releases the lock


def _file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_entry(entry: Path, key: str | None = None) -> JSONDict | None:
    """The record of an intact entry (its digest, key and every file's sha256 as recorded), else None."""
    try:
        meta = json.loads((entry / ENTRY).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(meta, dict) or meta.get("schema") != SCHEMA or meta.get("digest") != _digest(
        {k: v for k, v in meta.items() if k != "digest"}
    ):
        return None
    if meta.get("cache_key") != (key or entry.name) or not isinstance(meta.get("files"), dict):
        return None
    for name, want in meta["files"].items():
        p = entry / name
        if not p.is_file() or p.stat().st_size != meta.get("sizes", {}).get(name) or _file_sha256(p) != want:
            return None
    present = {p.name for p in entry.iterdir()}
    if present != {ENTRY, *meta["files"]}:
        return None
    return meta


#: families loaded into this process, by cache key: their report
_LOADED: dict[str, JSONDict] = {}


def _report(meta: JSONDict, built: bool, build_s: float) -> JSONDict:
    return {"cache_key": meta["cache_key"], "built": built, "build_s": build_s,
            "functions": list(meta["functions"]), "isa": meta["isa"]}


def _load(entry: Path, meta: JSONDict) -> None:
    names = _build.add_module(str(entry / meta["module"]))
    if sorted(names) != sorted(meta["kernels"]):  # pragma: no cover - the hashes matched
        core.remove_kernels(names)
        raise BuildError(f"the module of cache entry {entry} holds other kernels than its record")
    _build.publish(meta["prefix"], meta["model"])


def build(family: Family | Mapping[str, Any], *, rebuild: bool = False) -> JSONDict:
    """Make the functions of ``family`` callable: from the cache, or derived, compiled and checked now.

    Returns ``{"cache_key", "built", "build_s", "functions", "isa"}``: the entry's key, whether this call
    built it, the seconds the build took (0 when loaded), the C names of the functions (all starting
    with ``rt_<key[:12]>_``) and the SIMD table compiled beside the scalar one.

    Parameters
    ----------
    family : Family or mapping
        What to build (a mapping as :meth:`Family.from_mapping` takes it).
    rebuild : bool
        Build anew even when the cache holds an intact entry (replacing it), if this process has not
        loaded the family already.

    Raises
    ------
    MissingDependencyError
        A build is needed and CasADi (the ``codegen`` extra) is not installed.
    BuildError
        No compiler (the message names ``CC``), a failed compile (the compiler's last lines), or a
        module that differs from CasADi.
    """
    fam = family if isinstance(family, Family) else Family.from_mapping(family)
    tools = Toolchain.host()
    key = _digest(key_inputs(fam, tools))
    if key in _LOADED:
        return {**_LOADED[key], "built": False, "build_s": 0.0}
    root = cache_dir()
    entry = root / key
    meta = None if rebuild else _read_entry(entry, key)
    built, build_s = False, 0.0
    if meta is None:
        with _locked(root / f".{key}.lock"):
            meta = None if rebuild else _read_entry(entry, key)  # another process may have built it meanwhile
            if meta is None:
                t0 = time.perf_counter()
                meta = _build_entry(fam, key, tools, root)
                built, build_s = True, time.perf_counter() - t0
    if not built:
        _load(entry, meta)
    report = _report(meta, built, build_s)
    _LOADED[key] = report
    return report


def _build_entry(family: Family, key: str, tools: Toolchain, root: Path) -> JSONDict:
    """Build, check and enter the entry of ``key`` (under its lock); the module is loaded and published."""
    for stale in root.glob(f".{key}.tmp-*"):  # left by a build that was killed
        shutil.rmtree(stale, ignore_errors=True)
    cg = _codegen()
    t0 = time.perf_counter()
    prefix = f"rt_{key[:12]}"
    spec, functions = _derive(cg, family, prefix)
    tmp = Path(tempfile.mkdtemp(dir=root, prefix=f".{key}.tmp-"))
    try:
        kernels, companions = _compile(cg, tmp, prefix, functions, tools)
        module = tmp / f"{prefix}.so"
        tables = ["scalar", tools.isa] if tools.isa != "scalar" else ["scalar"]
        names = _build.add_module(str(module))
        try:
            worst, excluded = _check(spec, functions, companions, tables)
        except BaseException:  # a module that fails its check (or an interrupted one) is not used
            core.remove_kernels(names)
            raise
        import casadi  # loaded by the derivation; only its version is read here

        record: JSONDict = {
            "schema": SCHEMA,
            "cache_key": key,
            "prefix": prefix,
            "family": family.to_dict(),
            "functions": list(functions),
            "kernels": kernels,
            "isa": tools.isa,
            "tables": tables,
            "compiler": tools.to_dict(),
            "casadi_version": casadi.__version__,  # type: ignore[attr-defined]  # its stubs omit __version__
            "scarapid_version": __version__,
            "check": {"points": CHECK_POINTS, "rtol": CHECK_RTOL, "scale_tol": CHECK_SCALE_TOL,
                      "worst_fraction_of_tolerance": worst, "points_left_out_not_finite": excluded},
            "model": importlib.import_module(f"{cg.__name__}.emit").model_entry(spec, functions),
            "module": module.name,
            "files": {module.name: _file_sha256(module)},
            "sizes": {module.name: module.stat().st_size},
        }
        record["build_s"] = time.perf_counter() - t0
        record["digest"] = _digest(record)
        (tmp / ENTRY).write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
        entry = root / key
        if entry.exists():  # a damaged entry (or a rebuild): replaced, never used
            shutil.rmtree(entry)
        os.rename(tmp, entry)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    _build.publish(prefix, record["model"])
    return record


def _derive(cg: ModuleType, family: Family, prefix: str) -> tuple[Any, dict[str, Any]]:
    """The model and the kept functions {C name: GenFunction}, derived and checked by codegen."""
    mod_name, _, fn_name = family.builder.partition(":")
    try:
        builder = getattr(importlib.import_module(f"{cg.__name__}.{mod_name}"), fn_name)
    except (ImportError, AttributeError):
        raise ParameterError(f"family builder {family.builder!r} is not a function of the codegen package") from None
    try:
        spec = builder(prefix, **family.options)
    except (TypeError, ValueError) as exc:  # an option it does not take, a kind codegen does not define
        raise ParameterError(f"family {family.builder} with options {dict(family.options)}: {exc}") from None
    derived = importlib.import_module(f"{cg.__name__}.derive").derive(spec)
    if not family.functions:
        return spec, derived
    want = {f"{prefix}_{n}": n for n in family.functions}
    missing = sorted(n for full, n in want.items() if full not in derived)
    if missing:
        have = ", ".join(n.removeprefix(prefix + "_") for n in derived)
        raise ParameterError(f"family {family.builder}: no function(s) {missing}; it derives {have}")
    return spec, {n: g for n, g in derived.items() if n in want}


def _run(cmd: list[str], cwd: Path, what: str) -> None:
    _run_all([(cmd, what)], cwd)


def _run_all(jobs: Sequence[tuple[list[str], str]], cwd: Path) -> None:
    """Run the commands ``(command, what it does)`` side by side; BuildError naming the first that failed."""
    procs: list[tuple[subprocess.Popen[str], list[str], str]] = []
    try:
        for cmd, what in jobs:
            try:
                proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            except OSError as exc:
                raise _no_compiler(cmd[:1], f"does not run ({exc})") from None
            procs.append((proc, cmd, what))
        outputs = [(proc.communicate()[0], proc.returncode, cmd, what) for proc, cmd, what in procs]
    finally:
        for proc, _, _ in procs:  # an error or a Ctrl-C leaves no compiler running
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    for out, code, cmd, what in outputs:
        if code != 0:
            tail = "\n".join(out.strip().splitlines()[-25:])
            raise BuildError(f"{what} failed (exit {code}): {' '.join(cmd)}\n{tail}")


def _compile(cg: ModuleType, tmp: Path, prefix: str, functions: Mapping[str, Any],
             tools: Toolchain) -> tuple[list[str], dict[str, Any]]:
    """Write the family's lane kernels and compile its module into ``tmp``; (kernel names, companions)."""
    lanes = importlib.import_module(f"{cg.__name__}.lanes")
    src = tmp / "build"
    src.mkdir()
    files = lanes.render({prefix: dict(functions)})
    (src / "family_lanes.hpp").write_text(files[f"{prefix}_lanes.hpp"])
    (src / lanes.TABLE).write_text(files[lanes.TABLE])
    kernels = re.findall(r"^SCARAPID_LANE\((\w+),", files[lanes.TABLE], flags=re.M)
    companions = {f"{n}{lanes.COMPANION}": lanes.companion(g.function)
                  for n, g in functions.items() if lanes.is_rhs(g.function)}
    engine = engine_dir()
    common = [*tools.command, *tools.flags, "-DSCARAPID_FAMILY", "-I", str(src), "-I", str(engine), "-x", "c++"]
    units: list[tuple[str, str, tuple[str, ...]]] = [("scalar", "isa_scalar.cpp", ())]
    if tools.isa != "scalar":
        units.append((tools.isa, f"isa_{tools.isa}.cpp", ISA_FLAGS[tools.isa]))
    # the translation units are independent: compiled side by side (the tables take most of a build)
    jobs = [([*common, *flags, "-c", str(engine / name), "-o", str(src / f"{isa}.o")], f"compiling the {isa} table")
            for isa, name, flags in units]
    simd = [f"-DSCARAPID_MODULE_SIMD=isa_{tools.isa}"] if tools.isa != "scalar" else []
    jobs.append(([*common, *simd, "-c", str(engine / "module.cpp"), "-o", str(src / "module.o")],
                 "compiling the module's entry point"))
    _run_all(jobs, src)
    objects = [str(src / f"{isa}.o") for isa, _, _ in units] + [str(src / "module.o")]
    _run([*tools.command, "-shared", *objects, "-o", str(tmp / f"{prefix}.so"), *_LIBS], src, "linking the module")
    shutil.rmtree(src)
    return kernels, companions


# ---- the check against CasADi -----------------------------------------------------------------------
def _sample(rng: np.random.Generator, f: Any, params: Sequence[str], decl: Mapping[str, Any],
            nominal: Mapping[str, float], n: int) -> list[FloatArray]:
    """n random points of ``f``: parameters around their nominal values or by their declared domains."""
    out: list[FloatArray] = []
    for i, name in enumerate(f.name_in()):
        size = f.nnz_in(i)
        if name != "p":
            out.append(rng.uniform(-1.0, 1.0, (n, size)))
            continue
        cols = {}
        for pname in params:
            v0 = nominal.get(pname)
            domain = getattr(decl.get(pname), "domain", "real")
            if v0:
                cols[pname] = v0 * rng.uniform(0.5, 1.5, n)
            elif domain == "positive":
                cols[pname] = rng.uniform(0.5, 2.0, n)
            elif domain == "nonnegative":
                cols[pname] = rng.uniform(0.0, 1.0, n)
            else:
                cols[pname] = rng.uniform(-1.0, 1.0, n)
        for j in (1, 2):  # the centre of mass inside its link
            if f"L{j}" in cols and f"Lc{j}" in cols:
                cols[f"Lc{j}"] = cols[f"L{j}"] * rng.uniform(0.05, 0.95, n)
        out.append(np.column_stack([cols[p] for p in params]) if params else np.zeros((n, 0)))
    return out


def _reference(f: Any, inputs: Sequence[FloatArray]) -> list[FloatArray]:
    """CasADi's values at the points, each output (n, nnz) column-major per point."""
    n = inputs[0].shape[0]
    ref = f.map(n)(*[a.T for a in inputs])
    ref = ref if isinstance(ref, tuple) else (ref,)
    outs = []
    for j, r in enumerate(ref):
        rows, cols = f.size_out(j)
        outs.append(np.asarray(r).reshape(rows, cols, n, order="F").transpose(2, 1, 0).reshape(n, rows * cols))
    return outs


def _check(spec: Any, functions: Mapping[str, Any], companions: Mapping[str, Any],
           tables: Sequence[str]) -> tuple[float, int]:
    """Every kernel against CasADi on every table: the worst error as a fraction of the tolerance, and how
    many points were left out.

    The points are drawn where CasADi is finite (400 of them), inside the function's physical domain
    where it declares one (a closed loop's or reference's: a reachable path, a blend that fits the
    move; outside it the clamped inverse kinematics gives rounding noise amplified ~1e15). Three kinds
    are left out, as none says anything about the module and the shipped kernels behave alike there:
    the lane kernels can give inf or NaN where one of CasADi's branches hides it (a kernel not finite
    at more than half the points fails); at a discontinuity of the function itself a one-ulp
    difference of sin or cos flips the result (a point where the kernel gives CasADi's value just
    beside it, see :func:`_at_a_jump`); and where the function is so ill-conditioned that CasADi's
    own value moves beyond the tolerance when the inputs move by 1e-15 (:func:`_ill_conditioned`).
    Every other point must agree; at least 200 must remain.
    """
    rng = np.random.default_rng(int.from_bytes(hashlib.sha256(b"scarapid runtime check").digest()[:8], "little"))
    worst, excluded = 0.0, 0
    todo = [(n, g.function, g.params, g.domain) for n, g in functions.items()]
    todo += [(n, f, *(lambda g: (g.params, g.domain))(functions[n.removesuffix("_stiff")]))
             for n, f in companions.items()]
    decl = {p.name: p for p in (*spec.params, *spec.extra_params)}
    presets = list(spec.presets.values())
    nominal: dict[str, float] = dict(presets[0]) if presets else {}
    for name, f, params, domain in todo:
        names = (list(f.name_in()), list(f.name_out()))
        inputs, ref = _finite_points(rng, f, params, decl, nominal, name, 2 * CHECK_POINTS, domain)
        mask = np.ones(inputs[0].shape[0], dtype=bool)
        for table in tables:
            mask &= _kernel_finite(name, names, inputs, table)
        if mask.sum() < max(CHECK_POINTS, mask.size // 2):
            n_bad = int(mask.size - mask.sum())
            raise BuildError(f"the built module disagrees with CasADi: {name} is not finite at {n_bad} of "
                             f"{mask.size} random points where CasADi is; nothing was cached")
        excluded += int(mask.size - mask.sum())
        idx = np.flatnonzero(mask)
        inputs = [np.ascontiguousarray(a[idx]) for a in inputs]
        ref = [r[idx] for r in ref]
        keep = np.ones(idx.size, dtype=bool)
        for table in tables:
            got = core.evaluate(name, tuple(inputs), *names, None, 1, table)
            err = np.max(np.column_stack([_error(g, want) for g, want in zip(got, ref)]), axis=1)
            bad = np.flatnonzero(err > 1.0)
            jumps = _at_a_jump(rng, f, [a[bad] for a in inputs], [g[bad] for g in got])
            if not np.all(jumps):
                rest = bad[~jumps]
                jumps[~jumps] = _ill_conditioned(rng, f, [a[rest] for a in inputs], [r[rest] for r in ref])
            if not np.all(jumps):
                i = int(bad[np.flatnonzero(~jumps)[0]])
                raise BuildError(
                    f"the built module disagrees with CasADi: {name} ({table} table) is {err[i]:.3g} times the "
                    f"tolerance ({CHECK_RTOL:g} relative) off at a random point; nothing was cached"
                )
            keep[bad] = False
            worst = max(worst, float(np.max(err[keep], initial=0.0)))
        if keep.sum() < CHECK_POINTS:
            raise BuildError(f"the built module cannot be checked: {name} jumps at all but "
                             f"{int(keep.sum())} of {keep.size} random points; the check needs {CHECK_POINTS}")
        excluded += int(keep.size - keep.sum())
    return worst, excluded


def _error(got: FloatArray, want: FloatArray) -> FloatArray:
    """Per point, the largest error as a fraction of the tolerance (relative, or of the output's scale).

    ``want`` may be infinite at a point moved beside one near a pole (:func:`_at_a_jump`): its error is
    then infinite, never within the tolerance, and no floating-point warning is raised.
    """
    scale = np.max(np.abs(want), axis=1, keepdims=True)
    with np.errstate(invalid="ignore", over="ignore"):
        err = np.abs(got - want) / np.maximum(CHECK_RTOL * np.abs(want), CHECK_SCALE_TOL * np.maximum(scale, 1e-300))
    err = np.where(np.isnan(err), np.inf, err)
    return np.max(err, axis=1) if err.shape[1] else np.zeros(err.shape[0])


def _at_a_jump(rng: np.random.Generator, f: Any, inputs: Sequence[FloatArray], got: Sequence[FloatArray],
               tries: int = 8) -> np.ndarray:
    """Where the kernel's value is CasADi's value at a point within 1e-13 relative of the inputs.

    At a discontinuity of the function (a quantiser, a limit, a branch right at its threshold) a one-ulp
    difference of sin or cos, computed by the lane kernels' own polynomials, lands on the other side:
    the kernel then gives the function's value just beside the point. A wrong kernel matches no value
    nearby. Moves of 1e-15, 1e-14 and 1e-13 relative, each entry's sign at random, ``tries`` of each; a move
    where CasADi is not finite (out of the domain: an unreachable tip) matches nothing."""
    found = np.zeros(inputs[0].shape[0] if inputs else 0, dtype=bool)
    for size in (1e-15, 1e-14, 1e-13):
        for _ in range(tries):
            if found.all():
                return found
            moved = [a * (1.0 + size * rng.choice([-1.0, 1.0], a.shape)) for a in inputs]
            near = _reference(f, moved)
            with np.errstate(invalid="ignore"):  # (a NaN error is no match)
                found |= np.max(np.column_stack([_error(g, w) for g, w in zip(got, near)]), axis=1) <= 1.0
    return found


def _ill_conditioned(rng: np.random.Generator, f: Any, inputs: Sequence[FloatArray], want: Sequence[FloatArray],
                     tries: int = 4) -> np.ndarray:
    """Where CasADi's own value moves by more than the tolerance when the inputs move by 1e-15 relative.

    There a one-ulp difference of any intermediate value (the lane kernels' own sin and cos) can move
    the result as far: the point says nothing about the kernel. Such points are rare inside the
    physical domain (a tracking state through a near-singular gain, a feedforward that almost cancels
    the loop's own torque). ``tries`` moves, each entry's sign at random."""
    found = np.zeros(inputs[0].shape[0] if inputs else 0, dtype=bool)
    for _ in range(tries):
        if found.all():
            break
        moved = [a * (1.0 + 1e-15 * rng.choice([-1.0, 1.0], a.shape)) for a in inputs]
        near = _reference(f, moved)
        found |= np.max(np.column_stack([_error(g, w) for g, w in zip(near, want)]), axis=1) > 1.0
    return found


def _kernel_finite(name: str, names: tuple[list[str], list[str]], inputs: Sequence[FloatArray],
                   table: str) -> np.ndarray:
    """Where the compiled kernel's outputs are finite (the core refuses a batch with one that is not)."""
    try:
        core.evaluate(name, tuple(inputs), *names, None, 1, table)
        return np.ones(inputs[0].shape[0], dtype=bool)
    except ParameterError:
        pass
    ok = np.zeros(inputs[0].shape[0], dtype=bool)
    for i in range(ok.size):
        try:
            core.evaluate(name, tuple(a[i : i + 1] for a in inputs), *names, None, 1, table)
            ok[i] = True
        except ParameterError:
            pass
    return ok


def _finite_points(rng: np.random.Generator, f: Any, params: Sequence[str], decl: Mapping[str, Any],
                   nominal: Mapping[str, float], name: str, n: int,
                   domain: Any = None) -> tuple[list[FloatArray], list[FloatArray]]:
    """n random points where CasADi's value is finite, and that value.

    With ``domain`` (the function's physical domain, a CasADi function of the same inputs that is
    >= 0 inside: see the codegen's ``Reference.domain``) only points inside it: ten times as many are
    drawn per round, as that function is cheap beside most kernels.
    """
    got_in: list[list[FloatArray]] = []
    got_ref: list[list[FloatArray]] = []
    have = 0
    for _ in range(50):
        inputs = _sample(rng, f, params, decl, nominal, n if domain is None else 10 * n)
        if domain is not None:
            with np.errstate(invalid="ignore"):  # a NaN margin is outside
                inside = _reference(domain, inputs)[0][:, 0] >= 0
            inputs = [a[inside] for a in inputs]
            if not inside.any():
                continue
        ref = _reference(f, inputs)
        ok = np.all(np.column_stack([np.isfinite(r).all(axis=1) for r in ref]), axis=1)
        if ok.any():
            got_in.append([a[ok] for a in inputs])
            got_ref.append([r[ok] for r in ref])
            have += int(ok.sum())
        if have >= n:
            break
    if have < n:
        raise BuildError(f"{name}: only {have} of the random points are inside its domain (CasADi finite); "
                         f"the check needs {n}")
    inputs = [np.ascontiguousarray(np.concatenate(c)[:n]) for c in zip(*got_in)]
    ref = [np.concatenate(c)[:n] for c in zip(*got_ref)]
    return inputs, ref


# ---- listing and clearing ---------------------------------------------------------------------------
def cache_list() -> list[JSONDict]:
    """The intact entries of the cache: key, prefix, family, functions, isa, build time, size."""
    root = cache_dir()
    out = []
    for d in sorted(root.iterdir()) if root.is_dir() else ():
        if not _KEY.fullmatch(d.name) or not d.is_dir():
            continue
        meta = _read_entry(d)
        size = sum(p.stat().st_size for p in d.iterdir() if p.is_file())
        if meta is None:
            out.append({"cache_key": d.name, "intact": False, "bytes": size})
            continue
        out.append({"cache_key": d.name, "intact": True, "prefix": meta["prefix"], "family": meta["family"],
                    "functions": len(meta["functions"]), "isa": meta["isa"], "build_s": meta["build_s"],
                    "bytes": size})
    return out


def cache_clear() -> int:
    """Remove every entry (and every leftover of an interrupted build) from the cache; how many entries."""
    root = cache_dir()
    if not root.is_dir():
        return 0
    keys = {m.group(0) for p in root.iterdir() if (m := _KEY.search(p.name))}
    removed = 0
    for key in sorted(keys):
        lock = root / f".{key}.lock"
        with _locked(lock):  # waits for a build of this key to finish
            if (root / key).is_dir():
                shutil.rmtree(root / key)
                removed += 1
            for stale in root.glob(f".{key}.tmp-*"):
                shutil.rmtree(stale, ignore_errors=True)
            lock.unlink(missing_ok=True)
    return removed
