"""Sweep specs: the runs they describe (against itertools, numpy and scipy.stats.qmc directly) and bad input.

The command-line cases check the contract of every command: one line on
stderr, exit code 2, nothing written (the --out directory is not created).
"""

from __future__ import annotations

import itertools
import json
import socket
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import qmc

import scarapid
from scarapid.cli import main
from scarapid.errors import ParameterError
from scarapid.sweeps import read_spec


def spec_of(*axes, **top):
    return {"scenario": "zhang", **top, "axis": list(axes)}


def test_grid_product_order_and_values():
    s = read_spec(spec_of(
        {"key": "controller.KP[0]", "values": [8.0, 9.0]},
        {"keys": ["payload.mass_kg", "controller.KD[1]"], "values": [[0.0, 1.0, 2.0], [0.05, 0.07, 0.09]]},
        {"key": "controller.KI[1]", "logspace": [20.0, 40.0, 3]},
        {"keys": ["controller.KI[0]", "controller.KD[0]"], "linspace": [0.25, 0.75, 2]},
    ))
    zipped = [(0.0, 0.05), (1.0, 0.07), (2.0, 0.09)]
    expected = [
        {"controller.KP[0]": a, "payload.mass_kg": m, "controller.KD[1]": d, "controller.KI[1]": k,
         "controller.KI[0]": t, "controller.KD[0]": t}
        for a, (m, d), k, t in itertools.product([8.0, 9.0], zipped, np.geomspace(20.0, 40.0, 3),
                                                  np.linspace(0.25, 0.75, 2))
    ]
    assert s.n_runs == 2 * 3 * 3 * 2 == len(expected)
    assert s.rows(0, s.n_runs) == expected
    assert s.rows(5, 9) == expected[5:9]
    assert expected[2]["controller.KI[1]"] == pytest.approx(np.sqrt(20.0 * 40.0), rel=1e-15)


@pytest.mark.parametrize("method", ["random", "lhs", "sobol"])
def test_sampled_axes_are_scipy_qmc_draws(method):
    lo, hi = [0.0, 50.0], [4.0, 90.0]
    s = read_spec(spec_of({"keys": ["payload.mass_kg", "controller.KI[0]"], "sample": method, "n": 16,
                           "low": lo, "high": hi, "seed": 7}, chunk_size=5))
    if method == "random":
        u = np.random.default_rng(7).random((16, 2))
    elif method == "lhs":
        u = qmc.LatinHypercube(2, rng=7).random(16)
    else:
        u = qmc.Sobol(2, rng=7).random(16)
    x = qmc.scale(u, lo, hi)
    rows = s.rows(0, 16)
    assert [[r["payload.mass_kg"], r["controller.KI[0]"]] for r in rows] == x.tolist()
    assert s.n_chunks == 4 and s.chunk_range(3) == (15, 16)
    assert read_spec(spec_of({"keys": ["payload.mass_kg", "controller.KI[0]"], "sample": method, "n": 16,
                              "low": lo, "high": hi, "seed": 7})).rows(0, 16) == rows


def test_digests_follow_what_decides_the_runs():
    a = read_spec(spec_of({"key": "payload.mass_kg", "values": [0.0, 1.0]}, description="one"))
    b = read_spec(spec_of({"key": "payload.mass_kg", "values": [0.0, 1.0]}, description="two"))
    c = read_spec(spec_of({"key": "payload.mass_kg", "values": [0.0, 2.0]}))
    d = read_spec({**spec_of({"key": "payload.mass_kg", "values": [0.0, 1.0]}), "set": {"arm.m1": 11.0}})
    assert a.digest == b.digest != c.digest
    assert a.scenario_digest == c.scenario_digest != d.scenario_digest


BAD = [
    ({"key": "controller.KPP[0]", "values": [1.0]}, "controller.KPP[0]: [controller] KPP has no value to index"),
    ({"key": "controller.KPP", "values": [1.0]}, "unknown key 'KPP'"),
    ({"key": "contoller.KP", "values": [1.0]}, "unknown scenario section [contoller]"),
    ({"key": "payload.mass_kg", "values": []}, "values is empty"),
    ({"key": "payload.mass_kg", "linspace": [0.0, 1.0, 0]}, "the axis is empty"),
    ({"key": "payload.mass_kg", "linspace": [0.0, 1.0, 2.5]}, "num (the third entry) must be a whole number"),
    ({"key": "payload.mass_kg", "logspace": [0.0, 1.0, 3]}, "logspace start and stop must be > 0"),
    ({"key": "payload.mass_kg", "values": [-1.0]}, "mass_kg must be >= 0"),
    ({"key": "payload.mass_kg", "sample": "sobol", "n": 100, "low": 0.0, "high": 1.0},
     "balance properties of Sobol' points require n to be a power of 2"),
    ({"key": "payload.mass_kg", "sample": "lhs", "n": 8, "low": 1.0, "high": 0.0}, "low must be below high"),
    ({"key": "payload.mass_kg", "sample": "lhs", "n": 8, "low": -1.0, "high": 1.0}, "mass_kg must be >= 0"),
    ({"keys": ["payload.mass_kg", "controller.KI[0]"], "values": [[1.0], [1.0, 2.0]]}, "the same number of values"),
    ({"key": "payload.mass_kg", "keys": ["payload.mass_kg"], "values": [1.0]}, "exactly one of key and keys"),
    ({"key": "payload.mass_kg", "values": [1.0], "linspace": [0, 1, 2]}, "exactly one of values, linspace"),
    ({"key": "payload.mass_kg", "values": [1.0], "n": 3}, "n applies to a sampled axis"),
    ({"key": "payload.mass_kg", "valeus": [1.0]}, "unknown key 'valeus'"),
    ({"key": "payload", "values": [1.0]}, "expected SECTION.KEY"),
]


@pytest.mark.parametrize(("axis", "message"), BAD)
def test_bad_axes_name_the_key(axis, message):
    with pytest.raises(ParameterError) as exc:
        read_spec(spec_of(axis))
    assert message in str(exc.value)
    assert "[[axis]] 1" in str(exc.value) or "expected SECTION.KEY" in str(exc.value)


def test_bad_spec_keys():
    with pytest.raises(ParameterError, match="unknown key 'chunksize'"):
        read_spec({**spec_of({"key": "payload.mass_kg", "values": [1.0]}), "chunksize": 3})
    with pytest.raises(ParameterError, match="at least one"):
        read_spec({"scenario": "zhang"})
    with pytest.raises(ParameterError, match="neither a scenario file nor a preset"):
        read_spec(spec_of({"key": "payload.mass_kg", "values": [1.0]}, scenario="zang"))
    with pytest.raises(ParameterError, match="also set by"):
        read_spec(spec_of({"key": "payload.mass_kg", "values": [1.0]}, **{"set": {"payload.mass_kg": 2.0}}))
    with pytest.raises(ParameterError, match=r"\[set\].*unknown key 'KQ'"):
        read_spec(spec_of({"key": "payload.mass_kg", "values": [1.0]}, **{"set": {"controller.KQ": 2.0}}))
    with pytest.raises(ParameterError, match="chunk_size must be > 0"):
        read_spec(spec_of({"key": "payload.mass_kg", "values": [1.0]}, chunk_size=0))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


CLI_BAD = {
    "unknown key": ('[[axis]]\nkey = "controller.KPP"\nvalues = [1.0]\n', [], "unknown key 'KPP'"),
    "empty axis": ('[[axis]]\nkey = "payload.mass_kg"\nvalues = []\n', [], "values is empty"),
    "sobol size": ('[[axis]]\nkey = "payload.mass_kg"\nsample = "sobol"\nn = 100\nlow = 0.0\nhigh = 2.0\n', [],
                   "power of 2"),
    "unknown metric": ('[[axis]]\nkey = "payload.mass_kg"\nvalues = [1.0]\n[outputs]\nmetrics = ["J"]\n', [],
                       "unknown metric 'J'"),
    "unknown signal": ('[[axis]]\nkey = "payload.mass_kg"\nvalues = [1.0]\n[outputs]\nsignals = ["err"]\n', [],
                       "unknown signal 'err'"),
    "unreachable scheduler": ('[[axis]]\nkey = "payload.mass_kg"\nvalues = [1.0]\n',
                              ["--scheduler", "tcp://127.0.0.1:{port}", "--timeout", "1"], "cannot connect within 1 s"),
    "workers and scheduler": ('[[axis]]\nkey = "payload.mass_kg"\nvalues = [1.0]\n',
                              ["--scheduler", "tcp://127.0.0.1:{port}", "--workers", "2"], "not both"),
}


@pytest.mark.parametrize("case", list(CLI_BAD))
def test_cli_bad_input_one_line_exit_2_nothing_written(case, tmp_path, capsys):
    body, extra, message = CLI_BAD[case]
    spec = tmp_path / "s.toml"
    spec.write_text('scenario = "zhang"\n' + body)
    out = tmp_path / "new" / "parents" / "res"  # a refused sweep used to leave the parents it created
    port = _free_port()
    code = main(["sweep", str(spec), "--out", str(out), *[a.format(port=port) for a in extra]])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("scarapid: error: ") and message in err
    assert sorted(tmp_path.iterdir()) == [spec]


def test_cli_spec_must_be_toml(tmp_path, capsys):
    assert main(["sweep", str(tmp_path / "s.txt"), "--out", str(tmp_path / "r")]) == 2
    assert "a sweep spec is a .toml file" in capsys.readouterr().err
    assert main(["sweep", "summarize", str(tmp_path)]) == 2
    assert "holds no sweep" in capsys.readouterr().err


def test_loaded_scenario_is_the_preset_with_set():
    s = read_spec({**spec_of({"key": "payload.mass_kg", "values": [1.0]}), "set": {"controller.KP[1]": 5.0}})
    assert s.base.to_mapping() == scarapid.load_scenario("zhang", {"controller.KP[1]": 5.0}).to_mapping()


EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "sweeps"


def test_examples_read_and_describe_their_runs():
    sizes = {"zhang-design-space": 5 * 5 * 3 * 5 * 5 * 3, "zhang-payload-robustness": 121, "ngamsom-monte-carlo": 256}
    assert sorted(p.stem for p in EXAMPLES.glob("*.toml")) == sorted([*sizes, "zhang-pole-design"])
    for name, n in sizes.items():
        assert read_spec(EXAMPLES / f"{name}.toml").n_runs == n


def test_design_scenario_reproduces_the_appendix_gains():
    sc = scarapid.load_scenario(str(EXAMPLES / "zhang-pole-design.toml"))
    KP, KI, KD = sc.controller.gains(sc)
    # Zhang's appendix prints 3-4 digits; K_D2 is 0.57 % below the printed 0.076 (see the README)
    np.testing.assert_allclose(np.concatenate([KP, KI, KD]), [9.003, 3.937, 72.997, 31.917, 0.302, 0.076], rtol=6e-3)


def test_robustness_example_holds_the_tuners_gains(capsys):
    assert main(["zhang", "tune", "--json"]) == 0
    gains = json.loads(capsys.readouterr().out)["gains"]
    spec = read_spec(EXAMPLES / "zhang-payload-robustness.toml")
    assert {k: list(spec.fixed[f"controller.{k}"]) for k in ("KP", "KI", "KD")} == gains


def test_axes_whose_keys_need_each_other_are_checked_together():
    """A delay needs a sample time: on separate axes, each value is checked with the others' first values."""
    s = read_spec(spec_of({"key": "controller.delay_samples", "values": [0, 1]},
                          {"key": "controller.sample_time_s", "values": [1e-3, 2e-3]}))
    assert s.n_runs == 4 and s.rows(3, 4) == [{"controller.delay_samples": 1, "controller.sample_time_s": 2e-3}]
    with pytest.raises(ParameterError, match=r"\[\[axis\]\] 2 .*sample_time_s.* = -0.001"):
        read_spec(spec_of({"key": "controller.delay_samples", "values": [0, 1]},
                          {"key": "controller.sample_time_s", "values": [1e-3, -1e-3]}))
    with pytest.raises(ParameterError, match="delay_samples needs a digital controller"):
        read_spec(spec_of({"key": "controller.delay_samples", "values": [1]}))


# ---- counts from the spec arithmetic, bounded; values validated once per axis ----------------
HUGE = {
    "linspace 1e12": ([{"key": "payload.mass_kg", "linspace": [0.0, 1.0, 1e12]}], {},
                      "[[axis]] 1 (payload.mass_kg) has 1e+12 points, more than the 1,000,000 an axis may have"),
    "logspace 1e9": ([{"key": "payload.mass_kg", "logspace": [1.0, 2.0, 1e9]}], {}, "has 1e+09 points"),
    "sample n 1e11": ([{"key": "payload.mass_kg", "sample": "random", "n": 10**11, "low": 0.0, "high": 1.0}], {},
                      "has 1e+11 points"),
    "runs": ([{"key": "payload.mass_kg", "linspace": [0.0, 1.0, 10**6]},
              {"key": "controller.KP[0]", "linspace": [6.0, 12.0, 101]}], {"chunk_size": 10**4},
             "sweep spec has 1.01e+08 runs (1e+06 x 101), more than the 100,000,000 a sweep may have"),
    "chunks": ([{"key": "payload.mass_kg", "linspace": [0.0, 1.0, 10**5]},
                {"key": "controller.KP[0]", "values": [6.0, 12.0]}], {"chunk_size": 1},
               "sweep spec has 2e+05 chunks (2e+05 runs in chunks of 1), more than the 100,000 a sweep may have; "
               "raise chunk_size to at least 2"),
}


@pytest.mark.parametrize("case", list(HUGE))
def test_too_many_runs_or_chunks_refused_before_anything_is_built(case):
    import time

    axes, top, message = HUGE[case]
    t0 = time.perf_counter()
    with pytest.raises(ParameterError) as exc:
        read_spec(spec_of(*axes, **top))
    assert message in str(exc.value)
    assert time.perf_counter() - t0 < 1.0  # from the arithmetic: no axis built, no scenario per value


def test_counts_at_the_bounds_are_accepted_from_the_arithmetic():
    from scarapid.sweeps import spec as spec_mod

    s = read_spec(spec_of({"key": "payload.mass_kg", "linspace": [0.0, 1.0, spec_mod.MAX_AXIS_POINTS]},
                          {"key": "controller.KP[0]", "linspace": [6.0, 12.0, 100]}, chunk_size=1000))
    assert s.n_runs == spec_mod.MAX_RUNS == 10**8 and s.n_chunks == spec_mod.MAX_CHUNKS
    assert s.rows(10**8 - 1, 10**8) == [{"payload.mass_kg": 1.0, "controller.KP[0]": 12.0}]


def test_a_large_axis_is_validated_without_a_scenario_per_value():
    import time

    n = 10**5
    values = np.linspace(0.0, 60.0, n).tolist()
    t0 = time.perf_counter()
    s = read_spec(spec_of({"key": "payload.mass_kg", "values": values}))
    assert time.perf_counter() - t0 < 5.0  # it took 41 s with a Scenario per value
    assert s.n_runs == n
    bad = {"negative": (-1.0, "mass_kg must be >= 0"), "nan": (float("nan"), "mass_kg must be finite"),
           "a string": ("x", "mass_kg must be a number, got 'x'")}
    for what, (v, message) in bad.items():
        with pytest.raises(ParameterError, match=r"\[\[axis\]\] 1 \(payload.mass_kg\) = ") as exc:
            read_spec(spec_of({"key": "payload.mass_kg", "values": [*values[:54321], v, *values[54321:]]}))
        assert message in str(exc.value), what
    seeds = list(range(n))
    assert read_spec(spec_of({"key": "sensor.seed", "values": [*seeds[:777], 3.0, *seeds[777:]]})).n_runs == n + 1
    with pytest.raises(ParameterError, match=r"= 2.5: \[sensor\] seed must be an integer"):
        read_spec(spec_of({"key": "sensor.seed", "values": [*seeds[:777], 2.5, *seeds[777:]]}))
    zipped = {"keys": ["payload.mass_kg", "controller.KI[0]"], "values": [values, values[::-1]]}
    zipped["values"][1][600] = -3.0  # a negative integral gain is a design choice: accepted, as one by one
    assert read_spec(spec_of(zipped)).n_runs == n
    zipped["values"][0][99_999] = -2.0
    with pytest.raises(ParameterError, match=r"= \[-2.0, 0.0\]: \[payload\] mass_kg must be >= 0"):
        read_spec(spec_of(zipped))


def test_a_value_the_validation_does_not_try_fails_its_run_alone():
    """Beyond 16 values, the extremes stand for an axis; a value invalid in between fails as one run does."""
    import json

    from scarapid._build import DIGEST
    from scarapid.sweeps.layout import layout
    from scarapid.sweeps.runner import _probe, run_chunk

    values = [1000] * 10 + [999] + [1] * 10  # J_samples must divide the 1000 output samples: 999 does not
    s = read_spec(spec_of({"key": "requirement.J_samples", "values": values}))
    columns = layout(s, _probe(s))
    table, _ = run_chunk(json.dumps(s.base.to_mapping(), sort_keys=True), 0, s.rows(0, s.n_runs), columns, 1, DIGEST)
    failed = table.column("failed").to_pylist()
    assert [i for i, f in enumerate(failed) if f] == [10]
    assert "J_samples = 999" in failed[10] and "not on the output grid" in failed[10]
    assert table.column("J_mm2").to_pylist()[10] is None and table.column("J_mm2").null_count == 1


def test_a_sweep_over_what_a_design_depends_on_says_that_the_gains_follow_it():
    """A payload sweep of a designed controller re-designs the gains per run: the result says so."""
    from scarapid.sweeps.cli import redesign_note

    examples = Path(__file__).parents[1] / "examples" / "sweeps"
    design = {"scenario": "zhang-pole-design.toml"}
    over_payload = read_spec({**design, "axis": [{"key": "payload.mass_kg", "values": [0.0, 2.0]}]},
                             base_dir=examples)
    note = redesign_note(over_payload)
    assert note is not None and "designed again for every run" in note and "payload.mass_kg" in note
    # designs that do not move with the axes, and given gains, say nothing
    over_pole = read_spec({**design, "axis": [{"key": "controller.p_per_s[0]", "values": [20.0, 30.0]}]},
                          base_dir=examples)
    given = read_spec(spec_of({"key": "payload.mass_kg", "values": [0.0, 2.0]}))
    assert redesign_note(over_pole) is None and redesign_note(given) is None
    # the Riccati design (on the Adept 550) over its payload
    riccati = read_spec({"scenario": "ngamsom_robust_pid_on_adept550.toml",
                         "axis": [{"key": "payload.mass_kg", "values": [0.5, 1.0]}]}, base_dir=examples.parent)
    note = redesign_note(riccati)
    assert note is not None and "design = 'riccati'" in note and note.endswith("give the gains to hold them")
