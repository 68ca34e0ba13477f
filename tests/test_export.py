"""The exported C controller against scarapid's own digital simulation.

Independent facts used: the package's C compiled with the strict flags replays scarapid's
recorded torques; the exported step, called through ctypes as the controller of scarapid's
compiled plant (the measurement written here from the sensor model's definition), reproduces
the built-in digital simulation; every parameter of the C struct reaches the kernel input of
the same name (random parameters against the compiled step); the sanitizers; a float package
against its double twin; two packages of one family in one program.
"""

from __future__ import annotations

import ctypes
import inspect
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import ParameterError
from scarapid.cli import main
from scarapid.export import DOUBLE_TOLERANCE, FLOAT_TOLERANCE, export_controller
from scarapid.export.package import _compiler
from scarapid.kernels import evaluate
from scarapid.scenario.loops import closed_loop_entry
from scarapid.simulate import simulate

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
CC = _compiler()
needs_cc = pytest.mark.skipif(
    CC is None or shutil.which("make") is None, reason="no C compiler or make here: the exported C cannot be built"
)
#: the presets of the issue, as `scarapid export` arguments
PRESETS = {"zhang": ["--preset", "zhang", "--set", "controller.sample_time_s=0.001"],
           "ngamsom-case2": ["--preset", "ngamsom-case2", "--set", "controller.sample_time_s=0.001"]}
FAMILY = {"zhang": "zhang_lspb_drive_pid", "ngamsom-case2": "ngamsom_sinusoid_pid"}


def _env():
    """The environment for the C tools: without the sanitizer runtime a sanitizer run preloads."""
    return {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}


def make(d, *targets, check=True):
    proc = subprocess.run(["make", "-C", str(d), *targets], capture_output=True, text=True, env=_env(), timeout=600)
    if check:
        assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc


def cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def report(stdout: str) -> list[float]:
    """The check's relative difference per joint."""
    rel = [float(x) for x in re.findall(r"= (\S+) of the peak", stdout)]
    assert len(rel) == 2, stdout
    return rel


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """{preset: directory} of both presets exported by the command line, in double precision."""
    out = {}
    for name, args in PRESETS.items():
        d = tmp_path_factory.mktemp("export") / name
        assert main(["export", *args, "--out", str(d), "--no-measure"]) == 0
        out[name] = d
    return out


# ---- the package builds with the strict flags and replays scarapid's torques ---------------------
@needs_cc
@pytest.mark.parametrize("preset", list(PRESETS))
def test_make_check_replays_scarapids_torques(exported, preset):
    d = exported[preset]
    proc = make(d, "check")
    assert "-std=c99 -Wall -Wextra -Werror -pedantic" in proc.stdout
    rel = report(proc.stdout)
    assert max(rel) <= DOUBLE_TOLERANCE and "PASS" in proc.stdout
    assert re.search(r"step cost: median \S+ ns per call", proc.stdout)
    record = np.loadtxt(next(d.glob("*_record.txt")))
    sc = scarapid.load_scenario(preset, {"controller.sample_time_s": 0.001})
    assert record.shape == (round(sc.t_end / 1e-3), 11)  # t, q_meas, tau, then the reference (step_ref)
    # the recorded torques are the torques the built-in simulation holds after each sample: read
    # between samples where the output grid is finer (at a sample instant an adaptive run's output
    # may fall on either side of the jump), else at the next sample (a fixed-step output precedes it)
    res = sc.run()
    every = round(1e-3 / (res.t[1] - res.t[0]))
    held = res.tau[every // 2 :: every] if every > 1 else res.tau[1:]
    np.testing.assert_array_equal(record[:, 3:5], held[: record.shape[0]])


@needs_cc
def test_the_check_fails_on_a_torque_one_part_in_1e9_off_and_on_a_bad_record(exported, tmp_path):
    d = tmp_path / "pkg"
    shutil.copytree(exported["zhang"], d)
    rec = d / "zhang_record.txt"
    lines = rec.read_text().splitlines()
    k = len(lines) // 2
    cols = lines[k].split()
    cols[3] = repr(float(cols[3]) * (1 + 1e-9))
    rec.write_text("\n".join(lines[:k] + [" ".join(cols)] + lines[k + 1 :]) + "\n")
    proc = make(d, "check", check=False)
    assert proc.returncode != 0 and "FAILED" in proc.stdout
    assert 1e-10 < report(proc.stdout)[0] < 1e-8
    rec.write_text("0.0 1.0 2.0\n")
    proc = subprocess.run(["./zhang_check", "zhang_record.txt"], cwd=d, capture_output=True, text=True, env=_env())
    assert proc.returncode == 2 and "is not 't q1 q2 tau1 tau2'" in proc.stderr


STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]


def cc(d, *args):
    """The C compiler in directory ``d``; the finished process."""
    return subprocess.run([*CC, *args], cwd=d, capture_output=True, text=True, env=_env(), timeout=600)


def replay_main(name: str) -> str:
    """A program of the package's API alone: replays the record and prints every torque and memory bit for bit."""
    return (
        f'#include <stdio.h>\n#include "{name}_controller.h"\n'
        "int main(int argc, char **argv) {\n"
        f"  {name}_state s; double t, q1, q2, a, b; int i; FILE *f = fopen(argv[argc - 1], \"r\");\n"
        "  char line[512];\n"
        f"  {name}_init(&s, &{name}_scenario_params);\n"
        "  while (f && fgets(line, sizeof line, f)) {\n"
        f"    {name}_real q[2], tau[2];\n"
        "    if (line[0] == '#' || sscanf(line, \"%lf %lf %lf %lf %lf\", &t, &q1, &q2, &a, &b) != 5) continue;\n"
        f"    q[0] = ({name}_real)q1; q[1] = ({name}_real)q2;\n"
        f"    if ({name}_step(&s, ({name}_real)t, q, NULL, tau) != 0) return 1;\n"
        '    printf("%a %a", (double)tau[0], (double)tau[1]);\n'
        f'    for (i = 0; i < {name.upper()}_N_MEMORY; ++i) printf(" %a", (double)s.m[i]);\n'
        '    printf("\\n");\n  }\n  return f ? 0 : 2;\n}\n'
    )


# ---- the package compiles the way embedded projects build ------------------------------------------
@needs_cc
@pytest.mark.parametrize("preset", list(PRESETS))
def test_every_c_file_compiles_alone_with_the_strict_flags_and_no_pragma(exported, preset):
    """An IDE compiles each .c of the folder on its own: before, the kernel failed with unused-parameter errors."""
    d = exported[preset]
    sources = sorted(p.name for p in d.glob("*.c"))
    name = next(d.glob("*_controller.h")).name.removesuffix("_controller.h")
    assert sources == sorted(["check.c", f"{name}_controller.c", f"{name}_kernel.c", f"{name}_ref_kernel.c"])
    for src in sources:
        proc = cc(d, *STRICT, "-c", src, "-o", os.devnull)
        assert proc.returncode == 0 and proc.stderr == "", (src, proc.stderr)
    for f in [*d.glob("*.[ch]"), d / "Makefile", d / "CMakeLists.txt", d / "README.md"]:
        text = f.read_text()
        assert "#pragma" not in text and "__GNUC__" not in text, f.name
        assert f'#include "{name}_kernel.c"' not in text, f.name


@needs_cc
@pytest.mark.skipif(shutil.which("nm") is None or shutil.which("ar") is None, reason="no nm or ar here")
@pytest.mark.parametrize("preset", list(PRESETS))
def test_the_folder_compiled_as_a_whole_is_the_library(exported, preset, tmp_path):
    """Every .c at once, as an IDE builds the folder: objects with no symbol twice, no main, all prefixed;
    a program of the user's own main links against them (objects and archive) and steps the controller
    to the record; with <NAME>_CHECK_MAIN the same *.c is the check program, and it passes."""
    d = tmp_path / "pkg"
    shutil.copytree(exported[preset], d)
    name = next(d.glob("*_controller.h")).name.removesuffix("_controller.h")
    sources = sorted(p.name for p in d.glob("*.c"))
    proc = cc(d, *STRICT, "-c", *sources)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    objects = sorted(p.name for p in d.glob("*.o"))
    nm = subprocess.run(["nm", "-g", "--defined-only", *objects], cwd=d, capture_output=True, text=True, check=True)
    symbols = [line.split()[-1] for line in nm.stdout.splitlines() if line.strip() and not line.endswith(":")]
    assert len(symbols) == len(set(symbols)) > 20  # the kernel's API and helpers, the controller's three
    assert {f"{name}_init", f"{name}_step", f"{name}_scenario_params", f"{name}_kernel"} <= set(symbols)
    assert all(s.startswith(f"{name}_") for s in symbols), [s for s in symbols if not s.startswith(f"{name}_")]
    (d / "app.c").write_text(replay_main(name))
    record = np.loadtxt(d / f"{name}_record.txt")
    assert subprocess.run(["ar", "rcs", f"lib{name}.a", *objects], cwd=d, env=_env()).returncode == 0
    for inputs in (objects, [f"lib{name}.a"]):
        proc = cc(d, *STRICT, "app.c", *inputs, "-lm", "-o", "app")
        assert proc.returncode == 0 and proc.stderr == "", proc.stderr
        out = subprocess.run(["./app", f"{name}_record.txt"], cwd=d, capture_output=True, text=True, env=_env())
        rows = [[float.fromhex(v) for v in line.split()] for line in out.stdout.splitlines()]
        tau = np.array(rows)[:, :2]
        assert tau.shape == (record.shape[0], 2)
        assert np.max(np.abs(tau - record[:, 3:5])) <= DOUBLE_TOLERANCE * np.max(np.abs(record[:, 3:5]))
    proc = cc(d, *STRICT, f"-D{name.upper()}_CHECK_MAIN", *sources, "-lm", "-o", "check_all")
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    run = subprocess.run(["./check_all", "--no-timing", f"{name}_record.txt"], cwd=d, capture_output=True, text=True,
                         env=_env())
    assert run.returncode == 0 and "PASS" in run.stdout
    assert max(report(run.stdout)) <= DOUBLE_TOLERANCE


@needs_cc
@pytest.mark.parametrize("preset", list(PRESETS))
def test_the_kernel_translation_unit_is_the_generated_one_bit_for_bit(exported, preset, tmp_path):
    """The package's kernel is the shipped one (prefix renamed) under a prelude with only (void) casts added;
    the generated text without them warns under -Wextra, and both give the same bits on the whole replay."""
    from importlib import resources

    src = exported[preset]
    name = next(src.glob("*_controller.h")).name.removesuffix("_controller.h")
    entry = scarapid.manifest()["export"]["kernels"][FAMILY[preset]]
    shipped = resources.files("scarapid.export").joinpath("kernels", Path(entry["file"]).name).read_text()
    kernel = (src / f"{name}_kernel.c").read_text()
    casts = re.findall(r"(?: \(void\)\w+;)+", kernel)
    assert casts == [" (void)iw; (void)w; (void)mem;", " (void)mem;"]  # casadi_f0, <name>_kernel_release
    plain = re.sub(r"(?: \(void\)\w+;)+", "", kernel)
    start = plain.index("/* This file was automatically generated by CasADi")
    assert plain[start:] == shipped.replace(entry["function"], f"{name}_kernel")
    prelude = re.sub(r"/\*.*?\*/", "", plain[:start], flags=re.S).split("\n")
    assert [line for line in prelude if line] == [f'#include "{name}_kernel.h"', f"#define casadi_real {name}_real"]
    outputs = {}
    for variant, text in (("package", kernel), ("generated", plain)):
        d = tmp_path / variant
        shutil.copytree(src, d)
        (d / f"{name}_kernel.c").write_text(text)
        (d / "app.c").write_text(replay_main(name))
        proc = cc(d, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-O2", "app.c", f"{name}_controller.c",
                  f"{name}_kernel.c", f"{name}_ref_kernel.c", "-lm", "-o", "app")
        assert proc.returncode == 0, proc.stderr
        assert ("unused parameter" in proc.stderr) == (variant == "generated"), proc.stderr
        out = subprocess.run(["./app", f"{name}_record.txt"], cwd=d, capture_output=True, text=True, env=_env())
        assert out.returncode == 0
        outputs[variant] = out.stdout
    assert outputs["package"] == outputs["generated"]
    assert len(outputs["package"].splitlines()) == np.loadtxt(src / f"{name}_record.txt").shape[0]


@needs_cc
@pytest.mark.skipif(shutil.which("nm") is None, reason="no nm here")
def test_the_kernel_header_declares_every_function_the_kernel_defines(exported, tmp_path):
    d = exported["zhang"]
    header = (d / "zhang_kernel.h").read_text()
    declared = re.findall(r"\b(zhang_kernel\w*)\(", header)
    obj = tmp_path / "k.o"
    proc = cc(d, *STRICT, "-Wmissing-prototypes", "-Wstrict-prototypes", "-c", "zhang_kernel.c", "-o", str(obj))
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    nm = subprocess.run(["nm", "-g", "--defined-only", str(obj)], capture_output=True, text=True, check=True)
    defined = sorted(line.split()[-1] for line in nm.stdout.splitlines() if line.strip())
    assert sorted(declared) == defined and declared[0] == "zhang_kernel"
    assert "int zhang_kernel(const zhang_real** arg, zhang_real** res, int* iw, zhang_real* w, int mem);" in header


def _sanitizers_work() -> bool:
    if CC is None:
        return False
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "a.c"
        src.write_text("int main(void) { return 0; }\n")
        proc = subprocess.run([*CC, "-fsanitize=address,undefined", str(src), "-o", str(Path(tmp) / "a")],
                              capture_output=True, env=_env())
        return proc.returncode == 0


@needs_cc
@pytest.mark.skipif(not _sanitizers_work(), reason="the C compiler cannot build with -fsanitize=address,undefined")
@pytest.mark.parametrize("preset", list(PRESETS))
def test_the_replay_is_clean_under_asan_and_ubsan(exported, preset):
    proc = make(exported[preset], "sanitize")
    assert "-fsanitize=address,undefined" in proc.stdout and "PASS" in proc.stdout
    assert "runtime error" not in proc.stdout + proc.stderr and "AddressSanitizer" not in proc.stderr


@needs_cc
@pytest.mark.skipif(shutil.which("cmake") is None, reason="no cmake on this machine")
def test_the_cmake_build_runs_the_same_check(exported, tmp_path):
    d, b = exported["zhang"], tmp_path / "build"
    for cmd in (["cmake", "-S", str(d), "-B", str(b)], ["cmake", "--build", str(b)],
                ["ctest", "--test-dir", str(b), "--output-on-failure"]):
        proc = subprocess.run(cmd, capture_output=True, text=True, env=_env(), timeout=600)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (b / "libzhang_controller.a").exists()


# ---- ctypes: the exported step as the controller of scarapid's plant -----------------------------
class Binding:
    """The package's shared library through ctypes (structs laid out as in its header)."""

    def __init__(self, pkg, d: Path):
        make(d, "shared")
        self.lib = ctypes.CDLL(str(d / f"lib{pkg.name}_controller.so"))
        real = ctypes.c_float if pkg.precision == "float" else ctypes.c_double
        self.real = real
        fields = [(n, real) for n in pkg.params] + [(k, real * 2) for k in ("q0", "qd0", "xi0")]
        self.Params = type("Params", (ctypes.Structure,), {"_fields_": fields})
        self.State = type("State", (ctypes.Structure,),
                          {"_fields_": [("prm", ctypes.POINTER(self.Params)), ("m", real * 12)]})
        self.init = getattr(self.lib, f"{pkg.name}_init")
        self.init.argtypes = [ctypes.POINTER(self.State), ctypes.POINTER(self.Params)]
        self.init.restype = None
        self.step_fn = getattr(self.lib, f"{pkg.name}_step")
        self.step_fn.argtypes = [ctypes.POINTER(self.State), real, ctypes.POINTER(real), ctypes.POINTER(real),
                                 ctypes.POINTER(real)]
        self.step_fn.restype = ctypes.c_int
        self.step_ref_fn = getattr(self.lib, f"{pkg.name}_step_ref")
        self.step_ref_fn.argtypes = [ctypes.POINTER(self.State), real, *[ctypes.POINTER(real)] * 5]
        self.step_ref_fn.restype = ctypes.c_int
        self.scenario_params = self.Params.in_dll(self.lib, f"{pkg.name}_scenario_params")

    def params(self, values: dict, initial: dict):
        p = self.Params()
        for n, v in values.items():
            setattr(p, n, v)
        for k, v in initial.items():
            getattr(p, k)[:] = list(v)
        return p

    def step(self, state, t: float, q) -> np.ndarray:
        y, tau = (self.real * 2)(*q), (self.real * 2)()
        assert self.step_fn(ctypes.byref(state), t, y, None, tau) == 0
        return np.array(tau[:])

    def step_ref(self, state, t: float, q, q_ref, qd_ref, qdd_ref) -> np.ndarray:
        args, tau = [(self.real * 2)(*v) for v in (q, q_ref, qd_ref, qdd_ref)], (self.real * 2)()
        assert self.step_ref_fn(ctypes.byref(state), t, *args, tau) == 0
        return np.array(tau[:])

    def copy(self, state):
        """A second state with the same parameters and memory."""
        other = self.State()
        other.prm = state.prm
        other.m[:] = state.m[:]
        return other


def _package(tmp_path, sc, name, precision="double"):
    pkg = export_controller(sc, name=name, precision=precision, measure=False)
    d = tmp_path / name
    pkg.write(d)
    return pkg, d


def _measure(q, sc, u_sample):
    """The sensor model: noise sigma n_k, then rounding to whole encoder counts (README, [sensor])."""
    prm = sc.params()
    y = q + prm["sigma_n"] * u_sample[2:4]
    enc = np.array([prm["enc1"], prm["enc2"]])
    return np.where(enc > 0, np.floor(y * enc / (2 * np.pi) + 0.5) * (2 * np.pi / np.maximum(enc, 1)), y)


def closed_loop(sc, binding) -> tuple[np.ndarray, np.ndarray]:
    """q, q_dot at every sample with the C step as the controller of the scenario's plant.

    The plant is the scenario's own compiled loop between samples (the arm, or the arm behind its
    drive, with friction), integrated sample by sample over the scenario's breakpoints with its
    integrator and without its jump (so scarapid's controller never runs): at each sample the
    torque of the C step is put into the held-torque slot the plant reads.
    """
    pl = sc.plan
    Ts = sc.controller.sample_time_s
    n = round(sc.t_end / Ts)
    starts = np.concatenate([[0.0], pl.breaks])
    at_sample = np.flatnonzero(pl.u[:, 4] > 0)
    assert at_sample.size == n
    state = binding.State()
    prm = binding.scenario_params
    binding.init(ctypes.byref(state), ctypes.byref(prm))
    np.testing.assert_array_equal(np.array(state.m[:]), pl.x0[4:16])  # the scenario's initial memory
    x = pl.x0.copy()
    q, qd = np.empty((n + 1, 2)), np.empty((n + 1, 2))
    for k in range(n):
        q[k], qd[k] = x[0:2], x[2:4]
        row = at_sample[k]
        x[4:6] = binding.step(state, starts[row], _measure(x[0:2], sc, pl.u[row]))
        end = at_sample[k + 1] if k + 1 < n else starts.size
        t1 = starts[end] if end < starts.size else sc.t_end
        x = simulate(pl.rhs, [starts[row], t1], x, pl.p, u=pl.u[row:end], breakpoints=starts[row + 1 : end],
                     options=pl.options).x[-1]
    q[n], qd[n] = x[0:2], x[2:4]
    return q, qd


CLOSED_LOOPS = {
    "zhang": ("zhang", {"controller.sample_time_s": 1e-3}),
    "ngamsom-case2": ("ngamsom-case2", {"controller.sample_time_s": 1e-3, "simulation.t_end": 4.0}),
    "every effect": (str(EXAMPLES / "digital_pid_on_zhang_move.toml"), {}),
}


@needs_cc
@pytest.mark.parametrize("case", list(CLOSED_LOOPS))
def test_the_exported_step_in_the_loop_equals_the_builtin_digital_simulation(tmp_path, case):
    """Zhang's drive-level PID (AB4), Ngamsom case 2 (Dormand-Prince across square-wave switches) and
    the digital example (delay, Tustin, filter, encoders, noise, saturation, clamp, friction; RK4)."""
    source, overrides = CLOSED_LOOPS[case]
    sc = scarapid.load_scenario(source, overrides)
    pkg, d = _package(tmp_path, sc, "arm")
    q, qd = closed_loop(sc, Binding(pkg, d))
    res = sc.run()
    Ts = sc.controller.sample_time_s
    idx = np.rint(Ts * np.arange(q.shape[0]) / (res.t[1] - res.t[0])).astype(int)
    assert np.max(np.abs(q - res.q[idx])) <= 1e-9
    assert np.max(np.abs(qd - res.qd[idx])) <= 1e-9 * max(1.0, np.max(np.abs(res.qd)))
    assert np.max(np.abs(q[-1] - q[0])) > 0.1  # the arm moved


FAMILIES = {
    "zhang_lspb_drive_pid": ("zhang", {}),
    "ngamsom_sinusoid_pid": ("ngamsom-case2", {}),
    "zhang_lspb_ctc": (str(EXAMPLES / "computed_torque_on_zhang_move.toml"), {}),
    "zhang_lspb_smc": (str(EXAMPLES / "sliding_mode_on_zhang_move.toml"), {}),
    "ngamsom_sinusoid_ctc": ("ngamsom-case2", {"controller": {"kind": "ctc", "kp_per_s2": [400.0, 400.0],
                                                              "kd_per_s": [40.0, 40.0], "ki_per_s3": [800, 800]}}),
}


@needs_cc
@pytest.mark.parametrize("family", list(FAMILIES))
def test_every_parameter_reaches_its_kernel_input(tmp_path, family, rng):
    """Random parameters, times, angles and memories: the C step equals scarapid's compiled step."""
    source, overrides = FAMILIES[family]
    sc = scarapid.load_scenario(source, {"controller.sample_time_s": 1e-3, **overrides})
    pkg, d = _package(tmp_path, sc, "c")
    assert pkg.family == family
    b = Binding(pkg, d)
    step = closed_loop_entry(sc.plan.rhs)["step"]
    names = scarapid.signature(step).params
    flags = {"branch", "aw_mode", "delay", "disc", "est_exact"}
    # the path's geometry by a little (the move must stay inside the workspace), the rest by up to 25 %
    path = set(scarapid.signature(closed_loop_entry(sc.plan.rhs)["reference_function"]).params)
    for _ in range(40):
        values = dict(zip(names, sc.plan.p))
        for n in pkg.params:
            if n not in flags:
                f = rng.uniform(0.995, 1.005) if n in path else rng.uniform(0.8, 1.25)
                values[n] = values[n] * f + (0.1 * rng.uniform() if values[n] == 0 else 0)
        values.update({"aw_mode": float(rng.integers(3)), "delay": float(rng.integers(2)),
                       "disc": float(rng.integers(3)), "branch": float(rng.choice([-1, 1]))})
        if "est_exact" in values:
            values["est_exact"] = float(rng.integers(2))
        prm = b.params({n: values[n] for n in pkg.params}, pkg.initial)
        state = b.State()
        b.init(ctypes.byref(state), ctypes.byref(prm))
        m = rng.normal(size=12) * 0.1
        m[4:6] += sc.plan.x0[0:2]
        state.m[:] = list(m)
        t = rng.uniform(0, sc.t_end)
        q = sc.reference_at([t])["q_d"][0] + rng.normal(size=2) * 0.01
        tau = b.step(state, t, q)
        p = np.array([values[n] for n in names])
        want, m_next = evaluate(step, np.array([[t]]), q.reshape(1, 2), m.reshape(1, -1), p.reshape(1, -1))
        np.testing.assert_allclose(tau, want[0], rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))
        np.testing.assert_allclose(state.m[:], m_next[0], rtol=1e-12, atol=1e-12 * np.max(np.abs(m_next)))


# ---- float -----------------------------------------------------------------------------------------
@needs_cc
@pytest.mark.parametrize("preset", list(PRESETS))
def test_float_package_within_its_documented_tolerance(capsys, tmp_path, preset):
    d = tmp_path / "f"
    code, out, err = cli(capsys, "export", *PRESETS[preset], "--out", str(d), "--float", "--no-measure")
    assert code == 0, err
    header = next(d.glob("*_controller.h")).read_text()
    assert "_real;" in header and "typedef float" in header
    assert "#include <tgmath.h>" in next(d.glob("*_kernel.c")).read_text()
    for src in sorted(p.name for p in d.glob("*.c")):
        proc = cc(d, *STRICT, "-c", src, "-o", os.devnull)
        assert proc.returncode == 0 and proc.stderr == "", (src, proc.stderr)
    proc = make(d, "check")
    rel = report(proc.stdout)
    assert max(rel) <= FLOAT_TOLERANCE and "tolerance 1e-04" in proc.stdout
    assert min(rel) > 1e-9  # single precision, not double under another name


# ---- <name>_step_ref: the same controller on a reference given as an input ----------------------
def report_ref(stdout: str) -> tuple[list[float], list[float]]:
    """The check's relative difference of ``<name>_step_ref`` per joint, and its largest difference from
    ``<name>_step`` (N*m) per joint."""
    rel = [float(x) for x in re.findall(r"_step_ref on the recorded reference: max \|tau - tau_scarapid\| = \S+ "
                                        r"N\*m \((\S+) relative to the peak; tolerance \S+\): ok", stdout)]
    between = re.search(r"_step_ref - \w+_step: max \|difference\| = (\S+), (\S+) N\*m", stdout)
    assert len(rel) == 2 and between, stdout
    return rel, [float(between.group(1)), float(between.group(2))]


@needs_cc
@pytest.mark.skipif(not _sanitizers_work(), reason="the C compiler cannot build with -fsanitize=address,undefined")
@pytest.mark.parametrize("precision", ["double", "float"])
@pytest.mark.parametrize("preset", list(PRESETS))
def test_step_ref_on_the_recorded_reference_replays_as_tightly_as_step(exported, capsys, tmp_path, preset,
                                                                        precision):
    """Both presets, double and float: every .c alone with the strict flags, then `make check` and
    `make sanitize` replay the record through <name>_step_ref fed the reference recorded beside it,
    within the tolerance of <name>_step. The recorded reference is the scenario's own
    (Scenario.reference_at, the planned motion evaluated from the scenario's reference and arm)."""
    d = tmp_path / "pkg"
    if precision == "double":
        shutil.copytree(exported[preset], d)
        make(d, "clean")  # built here from its sources alone
    else:
        code, _, err = cli(capsys, "export", *PRESETS[preset], "--out", str(d), "--float", "--no-measure")
        assert code == 0, err
    name = next(d.glob("*_controller.h")).name.removesuffix("_controller.h")
    assert (d / f"{name}_ref_kernel.c").exists() and (d / f"{name}_ref_kernel.h").exists()
    for src in sorted(p.name for p in d.glob("*.c")):
        proc = cc(d, *STRICT, "-c", src, "-o", os.devnull)
        assert proc.returncode == 0 and proc.stderr == "", (src, proc.stderr)
    tol = DOUBLE_TOLERANCE if precision == "double" else FLOAT_TOLERANCE
    record = np.loadtxt(d / f"{name}_record.txt")
    peak = np.max(np.abs(record[:, 3:5]), axis=0)
    for target in ("check", "sanitize"):
        proc = make(d, target)
        assert "PASS" in proc.stdout and "runtime error" not in proc.stdout + proc.stderr
        assert max(report(proc.stdout)) <= tol
        rel, between = report_ref(proc.stdout)
        assert max(rel) <= tol
        # the two functions run the same arithmetic but the reference's: double agrees to rounding
        assert max(np.array(between) / peak) <= (1e-13 if precision == "double" else FLOAT_TOLERANCE)
    assert "-fsanitize=address,undefined" in proc.stdout
    sc = scarapid.load_scenario(preset, {"controller.sample_time_s": 0.001})
    want = sc.reference_at(record[:, 0])
    ref = np.column_stack([want["q_d"], want["q_d_dot"], want["q_d_ddot"]])
    if precision == "double":
        np.testing.assert_allclose(record[:, 5:11], ref, rtol=0, atol=1e-12 * np.max(np.abs(ref)))
    else:  # at float-rounded times from float-rounded parameters
        assert np.max(np.abs(record[:, 5:7] - ref[:, 0:2])) <= 1e-5
        assert np.max(np.abs(record[:, 5:7] - ref[:, 0:2])) > 0


#: the PID laws of the presets: dtau / d(q_ref, qd_ref) per joint from their gains, with the
#: integral's increment Ts * (forward: e_prev, backward: e, Tustin: (e + e_prev) / 2), i.e. a
#: share c = 0, 1, 1/2 of the integral gain times Ts on a change of e (the README's digital loop)
INTEGRAL_SHARE = {0: 0.0, 1: 1.0, 2: 0.5}


def _pid_gains(pkg, disc: int) -> tuple[np.ndarray, np.ndarray]:
    """(d tau / d q_ref, d tau / d qd_ref), 2 x 2, from the package's gains (drive-level or full PID)."""
    prm, c = pkg.params, INTEGRAL_SHARE[disc]
    if "KP1" in prm:  # Zhang's drive-level PID: V = (K_P e + K_D e_dot + K_I z) / r per joint
        kp, ki, kd = (np.diag([prm[f"{g}1"], prm[f"{g}2"]]) for g in ("KP", "KI", "KD"))
        return (kp + c * prm["Ts"] * ki) / prm["r"], kd / prm["r"]
    K = np.array([[prm[f"K{i}{j}"] for j in range(1, 7)] for i in (1, 2)])  # T_c = -K (int e, e, e_dot)
    return -(K[:, 2:4] + c * prm["Ts"] * K[:, 0:2]), -K[:, 4:6]


@needs_cc
@pytest.mark.parametrize("disc", list(INTEGRAL_SHARE))
@pytest.mark.parametrize("preset", list(PRESETS))
def test_a_reference_1e6_rad_off_changes_the_torque_as_the_pid_gains_say(tmp_path, preset, disc):
    """At samples along the record (memory from stepping the package), q_ref or qd_ref of one joint
    1e-6 off changes the torque by the PID's gains times 1e-6 (no torque or rate limit, no delay)."""
    sc = scarapid.load_scenario(preset, {"controller.sample_time_s": 1e-3})
    pkg, d = _package(tmp_path, sc, "arm")
    b = Binding(pkg, d)
    values = {**pkg.params, "tau_lim1": 0.0, "tau_lim2": 0.0, "rate_lim1": 0.0, "rate_lim2": 0.0, "delay": 0.0,
              "disc": float(disc)}
    prm = b.params(values, pkg.initial)
    state = b.State()
    b.init(ctypes.byref(state), ctypes.byref(prm))
    dq, dqd = _pid_gains(pkg, disc)
    delta = 1e-6
    rec, checked = pkg.record, 0
    for k in range(rec.shape[0]):
        t, q, r = rec[k, 0], rec[k, 1:3], rec[k, 5:11]
        if k % 97 == 50:
            base = b.step_ref(b.copy(state), t, q, r[0:2], r[2:4], r[4:6])
            for j in (0, 1):
                e = np.eye(2)[j] * delta
                moved = b.step_ref(b.copy(state), t, q, r[0:2] + e, r[2:4], r[4:6]) - base
                np.testing.assert_allclose(moved, dq[:, j] * delta, rtol=1e-6, atol=1e-6 * np.max(np.abs(dq)) * delta)
                moved = b.step_ref(b.copy(state), t, q, r[0:2], r[2:4] + e, r[4:6]) - base
                np.testing.assert_allclose(moved, dqd[:, j] * delta, rtol=1e-6,
                                           atol=1e-6 * np.max(np.abs(dqd)) * delta)
                # qdd_ref does not enter a PID law
                assert np.array_equal(b.step_ref(b.copy(state), t, q, r[0:2], r[2:4], r[4:6] + e), base)
            checked += 1
        b.step_ref(state, t, q, r[0:2], r[2:4], r[4:6])
    assert checked >= 10 and np.max(np.abs(dq)) > 1.0


@needs_cc
@pytest.mark.parametrize("family", list(FAMILIES))
def test_step_ref_on_the_reference_equals_the_compiled_step_and_ignores_the_scenarios(tmp_path, family, rng):
    """Random parameters, times, angles and memories: <name>_step_ref fed the planned motion at t (the
    compiled reference function) gives the compiled step's torque and memory, with every field of
    the scenario's reference in its parameters scrambled (it reads none of them)."""
    source, overrides = FAMILIES[family]
    sc = scarapid.load_scenario(source, {"controller.sample_time_s": 1e-3, **overrides})
    pkg, d = _package(tmp_path, sc, "c")
    b = Binding(pkg, d)
    cl = closed_loop_entry(sc.plan.rhs)
    step, ref_fn = cl["step"], cl["reference_function"]
    names, ref_names = scarapid.signature(step).params, scarapid.signature(ref_fn).params
    model = scarapid.signature(step).model
    arm = {p["name"] for p in scarapid.manifest()["models"][model]["params"]}
    own = [n for n in ref_names if n not in arm]  # the reference's own parameters
    assert own and set(own) <= set(pkg.params)
    flags = {"branch", "aw_mode", "delay", "disc", "est_exact"}
    for _ in range(25):
        values = dict(zip(names, sc.plan.p))
        for n in pkg.params:
            if n not in flags:
                f = rng.uniform(0.995, 1.005) if n in ref_names else rng.uniform(0.8, 1.25)
                values[n] = values[n] * f + (0.1 * rng.uniform() if values[n] == 0 else 0)
        values.update({"aw_mode": float(rng.integers(3)), "delay": float(rng.integers(2)),
                       "disc": float(rng.integers(3))})
        if "est_exact" in values:
            values["est_exact"] = float(rng.integers(2))
        scrambled = {n: (values[n] * 1.7 + 0.3 if n not in flags else -values[n]) if n in own else values[n]
                     for n in pkg.params}
        prm = b.params(scrambled, pkg.initial)
        state = b.State()
        b.init(ctypes.byref(state), ctypes.byref(prm))
        m = rng.normal(size=12) * 0.1
        m[4:6] += sc.plan.x0[0:2]
        state.m[:] = list(m)
        t = rng.uniform(0, sc.t_end)
        motion = dict(zip((n for n, _ in scarapid.signature(ref_fn).outputs),
                          evaluate(ref_fn, np.array([[t]]), np.array([[values[n] for n in ref_names]]))))
        q = motion["q_d"][0] + rng.normal(size=2) * 0.01
        tau = b.step_ref(state, t, q, motion["q_d"][0], motion["q_d_dot"][0], motion["q_d_ddot"][0])
        p = np.array([values[n] for n in names])
        want, m_next = evaluate(step, np.array([[t]]), q.reshape(1, 2), m.reshape(1, -1), p.reshape(1, -1))
        np.testing.assert_allclose(tau, want[0], rtol=1e-12, atol=1e-12 * np.max(np.abs(want)))
        np.testing.assert_allclose(state.m[:], m_next[0], rtol=1e-12, atol=1e-12 * np.max(np.abs(m_next)))


# ---- several controllers, one program --------------------------------------------------------------
@needs_cc
def test_two_packages_of_one_family_link_into_one_program(tmp_path):
    sc = scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3})
    for name, scen in (("left", sc), ("right", sc.with_({"controller.KP": [5.0, 2.0]}))):
        export_controller(scen, name=name, measure=False).write(tmp_path / name)
    main_c = tmp_path / "main.c"
    main_c.write_text(
        '#include <stdio.h>\n#include "left_controller.h"\n#include "right_controller.h"\n'
        "int main(void) {\n  left_state a; right_state b; double q[2] = {0.6, 0.3}, ta[2], tb[2];\n"
        "  left_init(&a, &left_scenario_params); right_init(&b, &right_scenario_params);\n"
        "  left_step(&a, 0.1, q, NULL, ta); right_step(&b, 0.1, q, NULL, tb);\n"
        '  printf("%.17g %.17g\\n", ta[0], tb[0]);\n  return 0;\n}\n'
    )
    exe = tmp_path / "both"
    # every .c of both folders, as a project that holds both builds them
    cmd = [*CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I", str(tmp_path / "left"), "-I",
           str(tmp_path / "right"), str(main_c), *map(str, sorted(tmp_path.glob("*/*.c"))), "-lm", "-o", str(exe)]
    assert len(list(tmp_path.glob("*/*.c"))) == 8
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env())
    assert proc.returncode == 0, proc.stderr
    ta, tb = map(float, subprocess.run([str(exe)], capture_output=True, text=True, env=_env()).stdout.split())
    assert ta != tb  # each its own gains


# ---- the command line: measurement, provenance, bad input -------------------------------------------
@needs_cc
def test_export_measures_the_step_and_writes_it_into_the_readme(capsys, tmp_path):
    d = tmp_path / "z"
    code, out, err = cli(capsys, "export", *PRESETS["zhang"], "--out", str(d), "--json")
    assert code == 0, err
    import json

    data = json.loads(out)
    m = data["measured"]
    assert data["family"] == "zhang_lspb_drive_pid" and data["precision"] == "double"
    # the exported C uses libm's sin/cos, the compiled lane kernels their own (within one ulp):
    # the double replay agrees to rounding (measured 1.1e-15), no longer bit for bit
    assert max(m["max_rel_diff"]) <= 1e-13 and 0 < m["step_ns_median"] < 1e5
    readme = (d / "README.md").read_text()
    assert f"costs **{m['step_ns_median']:.0f} ns** per call" in readme
    assert scarapid.DIGEST in readme and "zhang_step" in readme
    if shutil.which("valgrind"):
        assert m["instructions_per_step"] > 100 and f"{m['instructions_per_step']:.0f} instructions" in readme


def test_the_exported_scenario_file_rebuilds_the_same_package(tmp_path, exported):
    d = exported["zhang"]
    again = export_controller(scarapid.load_scenario(str(d / "scenario.toml")), measure=False)  # no name given
    assert again.name == "zhang"
    for name in ("zhang_controller.h", "zhang_controller.c", "zhang_kernel.h", "zhang_kernel.c", "zhang_record.txt",
                 "Makefile", "scenario.toml"):
        text = (d / name).read_text()
        assert again.files[name] == text.replace("scenario 'zhang'", "scenario 'scenario'"), name


def test_reexporting_a_packages_scenario_keeps_its_c_name(capsys, tmp_path):
    """Before, `scarapid export PKG/scenario.toml` named the new package after the file: scenario_*.c."""
    first, again, other = tmp_path / "first", tmp_path / "again", tmp_path / "other"
    code, _, err = cli(capsys, "export", *PRESETS["zhang"], "--name", "arm7", "--out", str(first), "--no-measure")
    assert code == 0, err
    toml = (first / "scenario.toml").read_text()
    assert toml.endswith('\n[export]\nname = "arm7"\n')
    assert scarapid.load_scenario(str(first / "scenario.toml")).export_name == "arm7"
    code, out, err = cli(capsys, "export", str(first / "scenario.toml"), "--out", str(again), "--no-measure", "--json")
    assert code == 0, err
    import json

    data = json.loads(out)
    assert data["name"] == "arm7" and "arm7_controller.c" in data["files"]
    assert sorted(p.name for p in again.iterdir()) == sorted(p.name for p in first.iterdir())
    for f in first.iterdir():
        assert (again / f.name).read_text() == f.read_text().replace("'zhang'", "'scenario'").replace(
            "**zhang**", "**scenario**"), f.name
    # --name still decides, and the new package records its own name
    code, _, err = cli(capsys, "export", str(first / "scenario.toml"), "--name", "arm8", "--out", str(other),
                       "--no-measure")
    assert code == 0, err
    assert (other / "arm8_kernel.c").exists() and 'name = "arm8"' in (other / "scenario.toml").read_text()
    # the package's scenario.toml still runs
    code, _, err = cli(capsys, "run", str(first / "scenario.toml"))
    assert code == 0, err


@pytest.mark.parametrize(
    ("table", "message"),
    [('name = 7', '[export] holds one key, name = "...", the C name of the exported package; got {\'name\': 7}'),
     ('nam = "arm"', "[export] holds one key"),
     ('name = "2fast"', "[export] name '2fast' must be a C identifier")],
)
def test_a_bad_export_table_is_refused_naming_it(capsys, tmp_path, table, message):
    src = tmp_path / "s.toml"
    sc = scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3})
    from scarapid.export.package import _toml

    src.write_text(_toml(sc.to_mapping()) + f"\n[export]\n{table}\n")
    d = tmp_path / "out"
    code, out, err = cli(capsys, "export", str(src), "--out", str(d), "--no-measure")
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not d.exists()


def test_the_kernel_is_the_shipped_one_with_its_prefix_renamed(exported):
    from importlib import resources

    entry = scarapid.manifest()["export"]["kernels"]["zhang_lspb_drive_pid"]
    shipped = resources.files("scarapid.export").joinpath("kernels", Path(entry["file"]).name).read_text()
    kernel = (exported["zhang"] / "zhang_kernel.c").read_text()
    plain = re.sub(r"(?: \(void\)\w+;)+", "", kernel)  # the casts of unused parameters (see the bit-for-bit test)
    assert plain.endswith(shipped.replace(entry["function"], "zhang_kernel"))
    assert entry["function"] not in kernel
    header = (exported["zhang"] / "zhang_controller.h").read_text()
    block = header[header.index("typedef struct {") : header.index("} zhang_params;")]
    fields = re.findall(r"^  zhang_real (\w+)(?:\[2\])?;", block, re.M)
    assert fields == [*entry["params"], "q0", "qd0", "xi0"]


def test_a_family_without_a_kernel_is_refused_naming_what_can_be_exported(monkeypatch):
    import copy

    from scarapid.export import package

    m = copy.deepcopy(scarapid.manifest())
    del m["export"]["kernels"]["zhang_lspb_drive_pid"]
    monkeypatch.setattr(package, "manifest", lambda: m)
    with pytest.raises(ParameterError, match="zhang_lspb_drive_pid has no exported kernel; exportable: ") as info:
        export_controller(scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3}), measure=False)
    for kind in ("'pid'", "'drive_pid'", "'smc'", "'ctc'", "'lspb'", "'sinusoid'"):
        assert kind in str(info.value)


#: a scenario of every exportable controller, on both references
WORDED = {"zhang": "zhang", "ngamsom-case2": "ngamsom-case2",
          "ctc": str(EXAMPLES / "computed_torque_on_zhang_move.toml"),
          "smc": str(EXAMPLES / "sliding_mode_on_zhang_move.toml")}


def test_every_exportable_component_words_itself_in_its_docstring():
    from scarapid.export.package import export_text, exportable

    controllers, references = set(), set()
    for source in WORDED.values():
        sc = scarapid.load_scenario(source, {"controller.sample_time_s": 1e-3})
        for component, seen in ((sc.controller, controllers), (sc.reference, references)):
            text = export_text(component)
            assert f"Exported as {text}." in " ".join(inspect.getdoc(type(component)).split())
            seen.add(component.kind)
    families = exportable().values()
    assert controllers == {f["controller"] for f in families}
    assert references == {f["reference"] for f in families}


def test_a_tampered_kernel_is_refused(monkeypatch):
    import copy

    from scarapid.export import package

    m = copy.deepcopy(scarapid.manifest())
    m["outputs"]["export/zhang_lspb_drive_pid_kernel.c"] = "0" * 64
    monkeypatch.setattr(package, "manifest", lambda: m)
    with pytest.raises(scarapid.StaleBuildError, match="differs from the manifest"):
        export_controller(scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3}), measure=False)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--preset", "zhang"], "continuous controller has no sampled step to export"),
        (["--preset", "zhang", "--set", "controller.kind='none'", "--set", "controller.sample_time_s=0.001"],
         "applies no control"),
        ([*PRESETS["zhang"], "--name", "2fast"], "must be a C identifier"),
        ([*PRESETS["zhang"], "--name", "static"], "must be a C identifier"),
    ],
)
def test_bad_exports_exit_2_with_one_line_and_write_nothing(capsys, tmp_path, argv, message):
    d = tmp_path / "out"
    code, out, err = cli(capsys, "export", *argv, "--out", str(d))
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not d.exists()


def test_export_needs_out_and_an_empty_directory_unless_forced(capsys, tmp_path):
    code, _, err = cli(capsys, "export", *PRESETS["zhang"])
    assert code == 2 and "export needs --out DIR" in err
    d = tmp_path / "busy"
    d.mkdir()
    (d / "mine.txt").write_text("keep me")
    code, _, err = cli(capsys, "export", *PRESETS["zhang"], "--out", str(d), "--no-measure")
    assert code == 2 and "exists and is not empty; give --force" in err
    assert sorted(p.name for p in d.iterdir()) == ["mine.txt"]
    code, _, err = cli(capsys, "export", *PRESETS["zhang"], "--out", str(d), "--no-measure", "--force")
    assert code == 0, err
    assert (d / "mine.txt").read_text() == "keep me" and (d / "zhang_controller.c").exists()


@needs_cc
def test_float_is_refused_where_its_rounding_exceeds_the_tolerance(capsys, tmp_path):
    """Computed torque at k_p = 4800 1/s^2 and 0.5 ms amplifies float rounding beyond 1e-4 of the peak."""
    d = tmp_path / "ctc"
    code, _, err = cli(capsys, "export", str(EXAMPLES / "computed_torque_on_zhang_move.toml"), "--set",
                       "controller.sample_time_s=0.0005", "--float", "--out", str(d))
    assert code == 2 and "export it in double precision" in err
    found = float(re.search(r"by up to (\S+) of the peak", err).group(1))
    assert FLOAT_TOLERANCE < found < 1e-2 and not d.exists()


def test_a_package_that_does_not_build_is_not_written(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "false")  # a compiler that always fails
    d = tmp_path / "out"
    code, _, err = cli(capsys, "export", *PRESETS["zhang"], "--out", str(d))
    assert code == 2 and "building zhang with false failed" in err
    assert not d.exists() and list(tmp_path.iterdir()) == []
    with pytest.raises(ParameterError, match="precision must be one of"):
        export_controller(scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3}), precision="half")
    with pytest.raises(ParameterError, match="must be a scarapid.Scenario"):
        export_controller("zhang")


@needs_cc
def test_the_readme_export_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    start = text.index("```python\n", text.index("### Embedded export")) + len("```python\n")
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(text[start : text.index("```", start)], "README.md", "exec"), namespace)
    assert max(namespace["pkg"].measured["max_rel_diff"]) <= 1e-13  # see above: rounding, not bits
    assert (tmp_path / "ngamsom_c" / "ngamsom_case2_controller.h").exists()


def test_the_export_api_documents_every_parameter():
    import inspect

    from scarapid.export import ControllerPackage

    for func in (export_controller, ControllerPackage.write):
        doc = inspect.getdoc(func)
        assert len(doc.splitlines()[0]) < 80
        missing = [p for p in inspect.signature(func).parameters if p != "self" and not re.search(rf"\b{p}\b", doc)]
        assert not missing, (func.__name__, missing)
