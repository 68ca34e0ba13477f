"""The exported C controller: the cost of one ``<name>_step`` call on this machine.

* ``export_step_zhang``: Zhang's drive-level PID with the LSPB reference (the preset at
  T_s = 1 ms), double precision; the target is <= 1 us per call.
* ``export_step_zhang_float``: the same in single precision.
* ``export_step_ngamsom``: Ngamsom case 2's PID with the sinusoid reference, double.

Each package is exported with ``scarapid.export.export_controller``, built by its own Makefile
(``-std=c99 -Wall -Wextra -Werror -pedantic -O2``) and timed by its ``make check``: after the
replay has matched scarapid's torques, the median over 11 repeats of whole replays of the record
(processor time), per call. With valgrind, ``make instructions`` adds the instructions per call
(callgrind, the step and everything it calls). No ratio: there is no baseline to run, only the
target.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import scarapid
from bench._timing import entry
from scarapid.export import export_controller

CASES = {
    "export_step_zhang": ("zhang", "double"),
    "export_step_zhang_float": ("zhang", "float"),
    "export_step_ngamsom": ("ngamsom-case2", "double"),
}
TARGET_S = 1e-6  # the step of the Zhang PID with the LSPB reference


def _make(d: Path, target: str) -> str:
    proc = subprocess.run(["make", "-C", str(d), target], capture_output=True, text=True, check=True, timeout=600)
    return proc.stdout


def _one(preset: str, precision: str) -> dict:
    sc = scarapid.load_scenario(preset, {"controller.sample_time_s": 1e-3})
    pkg = export_controller(sc, name="bench", precision=precision, measure=False)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp) / "pkg"
        pkg.write(d)
        out = _make(d, "check")
        m = re.search(r"median (\S+) ns per call \(min (\S+) ns; (\d+) repeats of (\d+) calls", out)
        rel = [float(x) for x in re.findall(r"= (\S+) of the peak", out)]
        ir = None
        if shutil.which("valgrind"):
            ir = float(re.search(r"instructions: (\S+) per", _make(d, "instructions")).group(1))
    median = float(m.group(1)) * 1e-9
    count = f"{ir:.0f} instructions per call" if ir else "no valgrind"
    what = (f"{pkg.family} ({precision}), {pkg.record.shape[0]} recorded samples replayed "
            f"{int(m.group(4)) // pkg.record.shape[0]} times per repeat; torque difference {max(rel):.2g} of the "
            f"peak; {count}")
    extra = {"instructions": ir, "max_rel_diff": rel, "min_s": float(m.group(2)) * 1e-9}
    if preset == "zhang" and precision == "double":
        extra["target_s"] = TARGET_S
        extra["target_met"] = median <= TARGET_S
    return entry(median, None, what, int(m.group(3)), **extra)


def run() -> dict:
    if shutil.which("make") is None or (shutil.which("cc") is None and shutil.which("gcc") is None):
        return {}
    return {name: _one(*case) for name, case in CASES.items()}
