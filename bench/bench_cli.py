"""The command line's start: whole ``scarapid --help`` and ``scarapid presets`` processes.

* ``cli_start_s``: the slower of the two medians of 7 whole-process runs each (``python -c`` running
  ``scarapid.cli.main`` as the console script does, output discarded); the target is <= 0.5 s.
  Alongside: each command's median, a bare ``python -c pass`` (the interpreter's own start on this
  machine, with this venv's site packages), how many modules each command leaves in ``sys.modules``,
  and the load average when it ran. No ratio: there is no baseline, only the target.
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import scarapid
from bench._timing import entry

REPEATS = 7
TARGET_S = 0.5
#: the console script's body, with a count of the modules loaded printed to stderr
SCRIPT = (
    "import sys\n"
    "from scarapid.cli import main\n"
    "rc = main(sys.argv[1:])\n"
    "print(len(sys.modules), file=sys.stderr)\n"
    "sys.exit(rc)\n"
)
COMMANDS = {"help": ["--help"], "presets": ["presets"]}


def _env() -> dict[str, str]:
    """The environment with this scarapid first on the path (the one the benchmark imported)."""
    src = str(Path(scarapid.__file__).resolve().parent.parent)
    return {**os.environ, "PYTHONPATH": os.pathsep.join([src, *filter(None, [os.environ.get("PYTHONPATH")])])}


def _once(argv: list[str], env: dict[str, str]) -> tuple[float, int]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", SCRIPT, *argv], capture_output=True, text=True, env=env,
                          check=True, timeout=120)
    elapsed = time.perf_counter() - t0
    return elapsed, int(proc.stderr.strip().splitlines()[-1])


def _bare(env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], env=env, check=True, timeout=120)
    return time.perf_counter() - t0


def run() -> dict:
    env = _env()
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    times: dict[str, list[float]] = {k: [] for k in COMMANDS}
    modules: dict[str, int] = {}
    bare = []
    _once(COMMANDS["help"], env)  # warm the file cache and the bytecode
    for _ in range(REPEATS):  # the commands alternately, so that a burst of load lands on both
        for name, argv in COMMANDS.items():
            t, n = _once(argv, env)
            times[name].append(t)
            modules[name] = n
        bare.append(_bare(env))
    medians = {k: statistics.median(v) for k, v in times.items()}
    slower = max(medians.values())
    what = (f"whole processes, median of {REPEATS}: scarapid --help {medians['help']:.3g} s "
            f"({modules['help']} modules), scarapid presets {medians['presets']:.3g} s ({modules['presets']} "
            f"modules); bare python -c pass {statistics.median(bare):.3g} s; load average {load}")
    extra = {"help_s": medians["help"], "presets_s": medians["presets"], "python_start_s": statistics.median(bare),
             "modules_help": modules["help"], "modules_presets": modules["presets"], "load_average": load,
             "target_s": TARGET_S, "target_met": slower <= TARGET_S}
    return {"cli_start_s": entry(slower, None, what, REPEATS, **extra)}
