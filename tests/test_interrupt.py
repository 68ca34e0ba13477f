"""Ctrl-C: every long compiled loop raises KeyboardInterrupt within 0.5 s and leaves the process usable.

Each case runs in a fresh interpreter: a timer thread sends SIGINT to the
process 1 s into a call that takes several seconds; the script measures the
time from the signal to KeyboardInterrupt, checks that a caller's ``out=``
buffer holds no partial result, and runs a short call afterwards.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

PRELUDE = """
import json, os, signal, threading, time
# a process started in the background inherits SIGINT ignored; Ctrl-C's handler must be there
signal.signal(signal.SIGINT, signal.default_int_handler)
import numpy as np
import scarapid
sent = {}
def fire():
    time.sleep(1.0)
    sent["t"] = time.perf_counter()
    os.kill(os.getpid(), signal.SIGINT)
def interrupted(call):
    threading.Thread(target=fire, daemon=True).start()
    t0 = time.perf_counter()
    try:
        call()
    except KeyboardInterrupt:
        t1 = time.perf_counter()
        return {"latency_s": t1 - sent["t"], "ran_s": t1 - t0}
    return {"latency_s": None, "ran_s": time.perf_counter() - t0}
"""

CASES = {
    "fixed-step run": """
arm = scarapid.model("ngamsom")
out = interrupted(lambda: arm.simulate([0.0, 100.0], [0.4, 1.2, 0, 0], tau=[0.5, -0.3], method="rk4", dt=1e-5))
out["after"] = float(arm.simulate([0.0, 0.1], [0.4, 1.2, 0, 0], method="rk4", dt=1e-3).x[-1, 0])
""",
    "batch on two threads": """
sc = scarapid.load_scenario("ngamsom-case1"); pl = sc.plan
buf = np.zeros((4000, 2, 6))
x0 = np.tile(pl.x0, (4000, 1))
out = interrupted(lambda: scarapid.simulate_batch(pl.rhs, [0.0, 20.0], x0, pl.p, u=pl.u, breakpoints=pl.breaks,
                                                  rtol=1e-9, atol=1e-11, n_threads=2, out=buf))
out["buffer_all_nan"] = bool(np.all(np.isnan(buf)))
out["after"] = float(scarapid.simulate(pl.rhs, [0.0, 0.1], pl.x0, pl.p, u=pl.u[0]).x[-1, 0])
""",
    "large Z grid": """
from scarapid.ngamsom import design as D
bx = D.box("paper")
rho, eta = np.linspace(0.01, 10, 6000), np.linspace(1, 200, 6000)
out = interrupted(lambda: D.zgrid(rho, eta, bx=bx, n_threads=2, chunk=6000))
out["after"] = float(D.zgrid(rho[:5], eta[:5], bx=bx).max_eig[0, 0])
""",
    "batched evaluation": """
arm = scarapid.model("zhang")
q = np.random.default_rng(0).uniform(-3, 3, (4_000_000, 2))
def many():
    for _ in range(1000):
        scarapid.evaluate("zhang_forward_dynamics", q, q, q, arm.p, n_threads=2)
out = interrupted(many)
out["after"] = float(arm.mass_matrix([0.1, 0.2])[0, 0])
""",
}


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_sigint_stops_the_loop_within_half_a_second(case):
    script = PRELUDE + textwrap.dedent(CASES[case]) + "\nprint(json.dumps(out))\n"
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": os.pathsep.join(  # the build under test first
                              [p for p in (os.environ.get("PYTHONPATH"), str(ROOT)) if p])})
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["latency_s"] is not None, f"{case}: finished after {out['ran_s']:.2f} s without being interrupted"
    assert out["latency_s"] < 0.5, f"{case}: KeyboardInterrupt {out['latency_s']:.3f} s after SIGINT"
    assert out.get("buffer_all_nan", True), "an interrupted batch left partial states in out="
    assert isinstance(out["after"], float)


#: commands that run for several seconds after they load the compiled core
COMMANDS = {
    "run": ["run", "--preset", "ngamsom-case1", "--set", "simulation.t_end=2000"],
    "study sampling": ["study", "sampling", "--preset", "zhang"],
    "ngamsom grid": ["ngamsom", "grid", "--n-rho", "3000", "--n-eta", "3000"],
    "zhang tune": ["zhang", "tune"],
    "zhang load-study": ["zhang", "load-study"],
}


def _env(*first: str) -> dict[str, str]:
    """The environment of a command line under test: ``first`` and the build under test on PYTHONPATH."""
    path = [*first, os.environ.get("PYTHONPATH", ""), str(ROOT)]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in path if p)}


def _sigint_dfl() -> None:
    """A process started in the background inherits SIGINT ignored: give the child Ctrl-C's default."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for_core(proc: subprocess.Popen[str], timeout_s: float = 120.0) -> None:
    """Wait until ``proc`` has mapped the compiled core: it is then inside the command, past start-up.

    The core loads only when a command runs (``main``'s handler is in place by then), so a signal
    sent after this lands in the command however loaded the machine is; a fixed delay does not.
    """
    import time

    maps = Path(f"/proc/{proc.pid}/maps")
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            if "scarapid/_core." in maps.read_text():
                return
        except OSError:  # the process ended
            break
        if proc.poll() is not None:
            break
        time.sleep(0.01)
    pytest.fail(f"the command never loaded the compiled core: {proc.poll()=}, {proc.communicate(timeout=30)}")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs /proc to see the core load")
@pytest.mark.parametrize("command", list(COMMANDS))
def test_ctrl_c_of_a_command_is_one_line_exit_130_and_writes_nothing(command, tmp_path):
    """A real SIGINT to the command line (the in-process test replaces ``Scenario.run``): any command, any loop."""
    import signal

    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "scarapid.cli", *COMMANDS[command], "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path,
                            env=_env(), preexec_fn=_sigint_dfl)
    _wait_for_core(proc)
    assert proc.poll() is None, f"{command} finished before the signal: {proc.communicate()}"
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert (proc.returncode, stderr, stdout) == (130, "scarapid: interrupted\n", ""), stderr
    assert sorted(tmp_path.iterdir()) == []  # no --out, no temporary sibling


def test_ctrl_c_inside_code_run_by_exec_still_exits_130(tmp_path):
    """A Ctrl-C that lands in code run by ``exec`` of a string (``dataclasses`` and SciPy build code so
    while modules import, after ``main`` started) exits 130, not killed by SIGINT (-2) under ``python -m``.

    CPython records such an interrupt as unhandled even though ``main`` catches it; here it is raised
    there deterministically, from a ``sitecustomize`` that replaces a step every command takes.
    """
    hook = tmp_path / "hook"
    hook.mkdir()
    (hook / "sitecustomize.py").write_text(textwrap.dedent("""
        import scarapid._progress as P
        P.configure = lambda enabled: exec("raise KeyboardInterrupt")
    """))
    argv = ["run", "--preset", "zhang", "--out", str(tmp_path / "out")]
    proc = subprocess.run([sys.executable, "-m", "scarapid.cli", *argv],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120, env=_env(str(hook)),
                          preexec_fn=_sigint_dfl)
    assert (proc.returncode, proc.stderr, proc.stdout) == (130, "scarapid: interrupted\n", ""), proc.stderr
    assert sorted(tmp_path.iterdir()) == [hook]


@pytest.mark.parametrize("target", ["main thread", "another thread"])
def test_a_deferred_ctrl_c_is_raised_after_the_step_not_inside_it(target):
    """``_sigint.deferred`` (around the compiled core's import and a cluster's start-up): a SIGINT sent to
    the blocked main thread, or to a thread started before that does not block it, raises nothing inside
    and KeyboardInterrupt once the step is done; the handler and the mask are as before."""
    script = textwrap.dedent(f"""
        import json, signal, threading, time
        signal.signal(signal.SIGINT, signal.default_int_handler)
        from scarapid import _sigint
        go, sent = threading.Event(), threading.Event()
        def other():
            go.wait()
            signal.pthread_kill(threading.get_ident() if {target!r} == "another thread" else main, signal.SIGINT)
            sent.set()
        main = threading.get_ident()
        threading.Thread(target=other, daemon=True).start()
        out = {{"inside": None, "after": None}}
        try:
            with _sigint.deferred():
                go.set()
                sent.wait()
                t0 = time.perf_counter()
                while time.perf_counter() - t0 < 0.3:  # Python code: where a raising handler would run
                    sum(range(100))
                out["inside"] = "completed"
        except KeyboardInterrupt:
            out["after"] = "KeyboardInterrupt"
        out["handler_restored"] = signal.getsignal(signal.SIGINT) is signal.default_int_handler
        out["mask_restored"] = signal.pthread_sigmask(signal.SIG_BLOCK, set()) == set()
        print(json.dumps(out))
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60, env=_env())
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == {"inside": "completed", "after": "KeyboardInterrupt", "handler_restored": True,
                                       "mask_restored": True}
