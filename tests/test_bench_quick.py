"""``scarapid bench --quick``: ratios measured in the run, beside the README's figures read from the README.

The run itself is a smoke test (one repeat per entry: every ratio a positive finite number, every entry
with the README's figure where the README has one); what makes the ratios real is that they are
measured, never typed. The figures they are printed beside come from ``recorded.json``, which must be
exactly what ``bench/recorded.py`` renders from the README's benchmark tables.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import sys
from pathlib import Path

import pytest

from scarapid import cli
from scarapid.bench import quick

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from bench import recorded as R  # noqa: E402  (the repository's bench/, beside src/)


def scarapid_json(*argv: str) -> tuple[int, dict, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(["bench", *argv, "--json"])
    return rc, json.loads(out.getvalue()) if rc == 0 else {}, err.getvalue()


def test_shipped_figures_are_the_readmes():
    shipped = quick.recorded()
    assert shipped == json.loads(R.text()), "README's benchmark figures changed: run bench/recorded.py"
    # the headline entries the quick run reproduces all have a README figure, with its machine line
    for name in ("zhang_vs_solve_ivp", "ngamsom_sim_vs_solve_ivp", "zgrid_vs_numpy", "zgrid_vs_naive",
                 "digital_vs_continuous", "digital_vs_python_loop", *quick.NEEDS_MAKE_BENCH):
        entry = shipped["entries"][name]
        assert entry["machine"] in shipped["machines"]
        assert entry["ratio"] > 0


def test_render_reads_the_bold_figure_and_the_machine_above():
    readme = ("Machine [X]: CPU Y, 2 cores, SIMD table avx2, load average 1; command `make bench`\n\n"
              "| entry | what | result |\n|---|---|---|\n"
              "| `zhang_vs_solve_ivp` | what | 1.5 ms vs 2 s: **1,333×** (min pair **900**) |\n")
    got = R.render(readme, ["zhang_vs_solve_ivp", "zgrid_vs_numpy"])
    assert got["entries"] == {"zhang_vs_solve_ivp": {"figure": "1,333×", "ratio": 1333.0, "machine": "X"}}
    assert got["machines"] == {"X": "CPU Y, 2 cores, SIMD table avx2, load average 1; command `make bench`"}
    with pytest.raises(ValueError, match="no Machine line"):
        R.render(readme.split("\n\n", 1)[1], ["zhang_vs_solve_ivp"])


@pytest.mark.outside_core
@pytest.mark.slow
def test_quick_run_measures_every_entry_beside_the_readme():
    rc, data, err = scarapid_json("--quick", "--repeats", "1")
    assert rc == 0, err
    assert set(data) == {"machine", "entries", "needs_make_bench", "readme_machines", "elapsed_s"}
    m = data["machine"]
    assert {"cpu", "simd_table", "cores", "load_average_1min", "load_average_1min_end", "pinned_to_one_cpu"} <= set(m)
    from scarapid._build import core

    assert m["simd_table"] == core.isa() and m["cores"] >= 1 and m["cpu"]
    assert list(data["entries"]) == list(quick.NAMES)
    for name, e in data["entries"].items():
        assert {"ratio", "min_ratio", "ours_s", "baseline_s", "repeats", "timing", "ours", "baseline",
                "readme"} <= set(e), name
        assert e["repeats"]["ours"] >= 1 and e["repeats"]["baseline"] >= 1
        for k in ("ratio", "min_ratio", "ours_s", "baseline_s"):
            assert isinstance(e[k], float) and math.isfinite(e[k]) and e[k] > 0, (name, k, e[k])
        assert e["min_ratio"] <= e["ratio"]
        assert e["readme"] == quick.recorded()["entries"].get(name)
    assert data["entries"]["fd_batch_vs_numpy"]["readme"] is None  # make bench's peer for it is JAX
    assert set(data["needs_make_bench"]) == set(quick.NEEDS_MAKE_BENCH)
    assert not set(data["needs_make_bench"]) & set(data["entries"])


def test_quick_text_prints_each_ratio_beside_the_readmes_figure():
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert cli.main(["bench", "--quick", "--repeats", "1", "--only", "digital_vs_continuous"]) == 0
    text = out.getvalue()
    fig = quick.recorded()["entries"]["digital_vs_continuous"]
    row = next(line for line in text.splitlines() if line.startswith("digital_vs_continuous"))
    assert f"{fig['ratio']:.3g} [{fig['machine']}]" in row
    assert "SIMD table" in text and "load average" in text and "fd_batch_vs_jax: README 1.76 [A]; needs JAX" in text


@pytest.mark.parametrize(("argv", "message"), [
    ((), "bench needs --quick"),
    (("--quick", "--repeats", "0"), "repeats must be > 0"),
    (("--quick", "--only", "zgrid"), "unknown entry 'zgrid'; valid: zhang_vs_solve_ivp"),
])
def test_bad_arguments_are_one_line_and_exit_2(argv, message):
    rc, _, err = scarapid_json(*argv)
    assert rc == 2
    assert message in json.loads(err)["error"]
