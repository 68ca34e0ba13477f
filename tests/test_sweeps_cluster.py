"""Sweeps on a real Dask LocalCluster with 2 worker processes.

Every expected dataset comes from elsewhere: a serial :func:`scarapid.run_batch`
of the same points in this process, or a fresh uninterrupted sweep. Checked:
rows equal the serial batch bit for bit (metrics, coordinates, failures,
downsampled signals); a worker killed mid-sweep changes nothing; SIGINT
mid-sweep exits cleanly with whole chunks on disk, no process left, and a
resume gives the uninterrupted files byte for byte; a truncated or
overwritten chunk is found and recomputed; another spec into the same
directory is refused unless forced; the summary's counts, best runs and
heat-map cells against the serial batch.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

import scarapid
from scarapid import sweeps
from scarapid.cli import main
from scarapid.errors import ParameterError, ScarapidError
from scarapid.sweeps.store import chunk_name

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import Client, LocalCluster

    me = psutil.Process()
    cl = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                      silence_logs=logging.CRITICAL)
    client = Client(cl)
    try:
        yield cl, client
    finally:
        workers = worker_processes(me)
        assert len(workers) == 2
        client.close()
        cl.close()
        assert_gone(workers)


def worker_processes(parent: psutil.Process) -> list[psutil.Process]:
    """The Dask worker processes below ``parent`` (not multiprocessing's resource tracker)."""
    return [p for p in parent.children(recursive=True) if "spawn_main" in " ".join(p.cmdline())]


def assert_gone(procs) -> None:
    gone, alive = psutil.wait_procs(procs, timeout=15)
    assert not [p for p in alive if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]


def run(spec, out, cluster, **kw):
    return sweeps.run(spec, out, scheduler=cluster[0].scheduler_address, progress=False, **kw)


#: grid x zipped (one zipped row diverges: a negative derivative gain) x Latin hypercube, signals kept
SPEC = {
    "scenario": "zhang",
    "chunk_size": 10,
    "axis": [
        {"key": "controller.KP[0]", "values": [6.0, 9.0, 12.0]},
        {"keys": ["payload.mass_kg", "controller.KD[1]"], "values": [[0.0, 2.0, 4.0], [0.05, 0.076, -5.0]]},
        {"key": "controller.KI[0]", "sample": "lhs", "n": 8, "low": 50.0, "high": 90.0, "seed": 3},
    ],
    "outputs": {"signals": ["e", "tau"], "signal_every": 50},
}


def expected_column(name: str, results) -> list:
    """The column ``name`` from the serial results, flattened independently of the sweep code."""
    out = []
    for r in results:
        m = r.metrics
        if name == "failed":
            out.append(m.get("failed"))
        elif name.startswith("requirement."):
            out.append(m["requirement"][name.split(".", 1)[1]] if r.ok else None)
        elif (hit := re.fullmatch(r"(\w+)\[(\d)\]", name)) and hit.group(1) in m:
            out.append(m[hit.group(1)][int(hit.group(2))])
        elif name in m:
            out.append(m[name])
        else:
            out.append(None)
    return out


@pytest.fixture(scope="module")
def swept(cluster, tmp_path_factory):
    spec = sweeps.read_spec(SPEC)
    out = tmp_path_factory.mktemp("sweep") / "res"
    res = run(spec, out, cluster)
    ref = scarapid.run_batch(spec.base, spec.rows(0, spec.n_runs), n_threads=1)
    return spec, out, res, ref


def test_rows_equal_serial_run_batch_bitwise(swept):
    spec, out, res, ref = swept
    assert res["complete"] and res["computed"] == spec.n_chunks == 8 and res["skipped"] == 0
    t = sweeps.load(out, kind="arrow")
    assert t.num_rows == spec.n_runs == 72
    assert t.column("run").to_pylist() == list(range(72))
    rows = spec.rows(0, 72)
    for key in ("controller.KP[0]", "payload.mass_kg", "controller.KD[1]", "controller.KI[0]"):
        assert t.column(key).to_pylist() == [r[key] for r in rows]
    failed = [i for i, r in enumerate(ref.results) if not r.ok]
    assert len(failed) == 24 and res["failed_runs"] == 24  # every KD2 = -5 run diverges
    metric_cols = [n for n in t.column_names if n not in ("run", "t_s") and "." not in n or n.startswith("requ")]
    assert {"e_tf_mm", "J_mm2", "max_abs_tau_Nm[1]", "requirement.J", "requirement_met", "failed"} <= set(metric_cols)
    for name in metric_cols:
        if name in ("e[0]", "e[1]", "tau[0]", "tau[1]"):
            continue
        assert t.column(name).to_pylist() == expected_column(name, ref.results), name
    for name, sig, j in (("e[0]", "e", 0), ("e[1]", "e", 1), ("tau[1]", "tau", 1)):
        want = [None if not r.ok else getattr(r, sig)[::50, j].tolist() for r in ref.results]
        assert t.column(name).to_pylist() == want
    assert t.column("t_s").to_pylist()[0] == ref.results[0].t[::50].tolist()
    df = sweeps.load(out)  # pandas
    assert df.shape == (72, t.num_columns) and df["J_mm2"].to_numpy()[0] == ref.results[0].metrics["J_mm2"]


def test_summary_against_serial_batch(swept, tmp_path):
    spec, out, res, ref = swept
    s = sweeps.summarize(out, axes=("controller.KP[0]", "payload.mass_kg"), agg="max")
    d = s["data"]
    met = np.array([r.metrics["requirement_met"] for r in ref.results])
    assert d["feasible"] == {"runs": int(met.sum()), "of": 72, "fraction": met.mean()}
    assert d["failed_runs"] == 24
    J = np.array([r.metrics["J_mm2"] if r.ok else np.inf for r in ref.results])
    pool = np.flatnonzero(met) if met.any() else np.flatnonzero(np.isfinite(J))
    best = pool[np.argsort(J[pool], kind="stable")][:5]
    assert [b["run"] for b in d["best"]] == best.tolist()
    rows = spec.rows(0, 72)
    kp = np.array([r["controller.KP[0]"] for r in rows])
    mass = np.array([r["payload.mass_kg"] for r in rows])
    hm = d["heatmap"]
    assert hm["x_values"] == [6.0, 9.0, 12.0] and hm["y_values"] == [0.0, 2.0, 4.0]
    Jn = np.where(np.isfinite(J), J, np.nan)
    for iy, m in enumerate(hm["y_values"]):
        for ix, k in enumerate(hm["x_values"]):
            cell = Jn[(kp == k) & (mass == m)]
            want = None if np.all(np.isnan(cell)) else float(np.nanmax(cell))
            assert hm["values"][iy][ix] == want
    feas = d["feasibility"]["values"]
    for iy, m in enumerate(hm["y_values"]):
        for ix, k in enumerate(hm["x_values"]):
            assert feas[iy][ix] == met[(kp == k) & (mass == m)].mean()
    assert "feasible (requirement met)" in s["text"] and "J_mm2 (mm^2)" in s["text"]
    code = main(["sweep", "summarize", str(out), "--out", str(tmp_path / "s"), "--agg", "max",
                              "--heatmap", "controller.KP[0]", "payload.mass_kg"])
    assert code == 0
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == ["feasibility.png", "heatmap.png", "summary.json"]
    assert (tmp_path / "s" / "heatmap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # --log: the same cells on a logarithmic colour scale; a metric with a zero cell is refused
    from matplotlib.colors import LogNorm

    s = sweeps.summarize(out, axes=("controller.KP[0]", "payload.mass_kg"), agg="max", log=True)
    assert s["data"]["heatmap"]["values"] == hm["values"] and s["data"]["heatmap"]["log"] is True
    fig = s["figures"]["heatmap.png"]()
    assert isinstance(fig.axes[0].images[0].norm, LogNorm) and "log scale" in fig.axes[1].get_ylabel()
    assert main(["sweep", "summarize", str(out), "--out", str(tmp_path / "slog"), "--log"]) == 0
    with pytest.raises(ParameterError, match="--log needs a positive saturated_fraction"):
        sweeps.summarize(out, axes=("controller.KP[0]", "payload.mass_kg"), value="saturated_fraction[0]", log=True)


def test_summary_knows_the_gain_columns_and_their_units(swept):
    """The gains each run used (``controller.<name>``) get the unit recorded with the column (in
    ``_sweep.json`` and the Parquet field metadata), not one guessed from the name, and are a --value."""
    import pyarrow.parquet as pq

    from scarapid.sweeps import store

    spec, out, res, ref = swept
    schema = pq.read_schema(out / chunk_name(0))
    recorded = {c["name"]: c["unit"] for c in store.read_manifest(out)["columns"]["controller"]}
    assert {f.name: f.metadata[b"unit"].decode() for f in schema if f.name.startswith("controller.")
            and f.metadata} == recorded
    s = sweeps.summarize(out, axes=("controller.KP[0]", "payload.mass_kg"), value="controller.KD2", agg="max")
    units = s["data"]["units"]
    assert {k: units[k] for k in recorded} == recorded
    assert (units["controller.KP1"], units["controller.KI1"], units["controller.KD2"], units["controller.J_m"]) == (
        "N*m/rad", "N*m/(rad*s)", "N*m*s/rad", "kg*m^2")
    # the heat map of the derivative gain of joint 2: the zipped axis gives it with the payload
    hm = s["data"]["heatmap"]
    kd2 = {0.0: 0.05, 2.0: 0.076, 4.0: -5.0}
    assert hm["values"] == [[kd2[m]] * 3 for m in hm["y_values"]]
    fig = s["figures"]["heatmap.png"]()
    assert fig.axes[1].get_ylabel().startswith("controller.KD2 (N*m*s/rad), max per cell")
    with pytest.raises(ParameterError, match=r"^--value 'controller.KX1' is not a numeric metric or a controller "
                                             r"parameter of this sweep; have .*controller\.KP1"):
        sweeps.summarize(out, value="controller.KX1")


def test_damaged_chunk_is_found_and_recomputed(swept, tmp_path, cluster):
    spec, out, res, ref = swept
    work = tmp_path / "res"
    shutil.copytree(out, work)
    before = {p.name: p.read_bytes() for p in work.glob("chunk-*.parquet")}
    (work / chunk_name(3)).write_bytes(before[chunk_name(3)][: len(before[chunk_name(3)]) // 2])  # truncated
    raw = bytearray(before[chunk_name(5)])
    raw[len(raw) // 3 : len(raw) // 3 + 64] = bytes(64)  # overwritten in the middle, footer intact
    (work / chunk_name(5)).write_bytes(bytes(raw))
    with pytest.raises(ParameterError, match="chunk-000003.parquet"):
        sweeps.load(work)
    notes = []
    res2 = run(spec, work, cluster, log=notes.append)
    assert res2["recomputed"] == [3, 5] and res2["computed"] == 2 and res2["skipped"] == 6
    assert len(notes) == 2 and "chunk-000003.parquet is damaged" in notes[0]
    assert {p.name: p.read_bytes() for p in work.glob("chunk-*.parquet")} == before
    again = run(spec, work, cluster)
    assert again["computed"] == 0 and again["skipped"] == 8


def test_other_spec_into_same_directory_is_refused_unless_forced(swept, tmp_path, cluster):
    spec, out, res, ref = swept
    work = tmp_path / "res"
    shutil.copytree(out, work)
    before = {p.name: p.read_bytes() for p in work.iterdir()}
    other = sweeps.read_spec({**SPEC, "axis": SPEC["axis"][:2]})
    with pytest.raises(ParameterError, match="another spec"):
        run(other, work, cluster)
    base_changed = dataclasses.replace(spec, base=spec.base.with_({"arm.m1": 11.0}))  # e.g. an edited scenario file
    assert base_changed.digest == spec.digest
    with pytest.raises(ParameterError, match="another base scenario"):
        run(base_changed, work, cluster)
    assert {p.name: p.read_bytes() for p in work.iterdir()} == before
    res2 = run(other, work, cluster, force=True)
    assert res2["computed"] == other.n_chunks == 1
    assert sorted(p.name for p in work.iterdir()) == ["_sweep.json", chunk_name(0)]
    ref_other = scarapid.run_batch(other.base, other.rows(0, other.n_runs), n_threads=1, signals=False)
    assert sweeps.load(work, kind="arrow").column("J_mm2").to_pylist() == expected_column("J_mm2", ref_other.results)


@pytest.mark.outside_core
def test_killed_worker_changes_nothing(cluster, tmp_path):
    cl, client = cluster
    spec = sweeps.read_spec({"scenario": "zhang", "chunk_size": 20, "axis": [
        {"key": "controller.KP[0]", "linspace": [6.0, 12.0, 20]},
        {"key": "controller.KI[1]", "linspace": [25.0, 40.0, 30]}]})
    pids = list(client.run(os.getpid).values())
    killed = []

    def kill_one(chunk_id):
        if not killed:
            os.kill(pids[0], signal.SIGKILL)
            killed.append(chunk_id)

    res = run(spec, tmp_path / "res", cluster, on_chunk=kill_one)
    assert len(killed) == 1  # killed after the first chunk, with the other chunks queued or running
    assert_gone([psutil.Process(pids[0])] if psutil.pid_exists(pids[0]) else [])
    assert res["complete"] and res["computed"] == spec.n_chunks == 30
    ref = scarapid.run_batch(spec.base, spec.rows(0, spec.n_runs), n_threads=1, signals=False)
    t = sweeps.load(tmp_path / "res", kind="arrow")
    for name in ("e_tf_mm", "J_mm2", "max_abs_tau_Nm[0]", "requirement_met"):
        assert t.column(name).to_pylist() == expected_column(name, ref.results)
    client.wait_for_workers(2, timeout=60)  # the nanny restarted it: the cluster is whole again


def interrupt_cli_sweep(tmp_path, sig, after_chunks: int):
    """Run ``scarapid sweep`` with its own 2-worker cluster, send ``sig`` once ``after_chunks`` chunks are on disk.

    Checks the clean exit (code 130, one line on stderr, no worker process left); returns (spec, out).
    """
    spec_file = tmp_path / "s.toml"
    spec_file.write_text('scenario = "zhang"\nchunk_size = 25\n[[axis]]\nkey = "controller.KP[1]"\n'
                         'linspace = [3.0, 6.0, 40]\n[[axis]]\nkey = "payload.mass_kg"\nlinspace = [0.0, 4.0, 50]\n')
    out = tmp_path / "res"
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "scarapid.cli", "sweep", str(spec_file), "--out", str(out), "--workers", "2"]
    # (a process started in the background inherits SIGINT ignored: give the command Ctrl-C's)
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while len(list(out.glob("chunk-*.parquet"))) < after_chunks:
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.02)
    children = worker_processes(psutil.Process(proc.pid))
    assert len(children) == 2
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert stderr.strip().count("\n") == 0 and "interrupted:" in stderr and "run the same command again" in stderr
    assert_gone(children)
    return sweeps.read_spec(spec_file), out


@pytest.mark.outside_core
def test_sigterm_stops_like_ctrl_c(tmp_path):
    spec, out = interrupt_cli_sweep(tmp_path, signal.SIGTERM, 1)
    st = sweeps.status(out)
    assert 1 <= st["chunks_done"] < st["n_chunks"]
    assert len(sweeps.load(out)) == st["runs_done"]


@pytest.mark.outside_core
def test_sigint_mid_sweep_then_resume_equals_uninterrupted(cluster, tmp_path):
    spec, out = interrupt_cli_sweep(tmp_path, signal.SIGINT, 2)
    st = sweeps.status(out)
    assert 2 <= st["chunks_done"] < st["n_chunks"] == 80
    assert not [p for p in out.iterdir() if p.name.startswith(".")]
    sweeps.load(out)  # every chunk on disk is whole
    res = run(spec, out, cluster)
    assert res["computed"] == 80 - st["chunks_done"] and res["complete"]
    fresh = run(spec, tmp_path / "fresh", cluster)
    assert fresh["computed"] == 80
    files = sorted(p.name for p in out.iterdir())
    assert files == sorted(p.name for p in (tmp_path / "fresh").iterdir())
    for name in files:
        assert (out / name).read_bytes() == (tmp_path / "fresh" / name).read_bytes(), name


EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "sweeps"


def test_example_runs_and_summarizes_from_the_command_line(cluster, tmp_path, capsys):
    out = tmp_path / "res"
    spec = EXAMPLES / "zhang-payload-robustness.toml"
    assert main(["sweep", str(spec), "--out", str(out), "--scheduler", cluster[0].scheduler_address, "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["complete"] and res["computed"] == res["n_chunks"] == 8
    assert main(["sweep", "summarize", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    df = sweeps.load(out)
    assert d["status"]["runs_done"] == len(df) == 121
    assert d["feasible"]["runs"] == int(df["requirement_met"].sum())
    assert d["heatmap"]["x_values"] == df["payload.mass_kg"].tolist()
    assert d["heatmap"]["values"] == df["J_mm2"].tolist()
    readme = (EXAMPLES.parent.parent / "README.md").read_text()  # the README's row for this example
    assert df["requirement_met"].all() and "meet the requirement at every tip mass up to 60 kg" in readme
    assert f"J grows from {df['J_mm2'].iloc[0]:.3g} mm² to {df['J_mm2'].iloc[-1]:.3g} mm²" in readme
    assert sorted(p.name for p in (out / "_summary").iterdir()) == ["feasibility.png", "heatmap.png", "summary.json"]


@pytest.mark.parametrize(("name", "shrink", "axes"), [
    # the full examples take 10-20 s here; the same spec on fewer points exercises the same path
    ("ngamsom-monte-carlo", lambda ax: {**ax, "n": 8} if "sample" in ax else {**ax, "values": ax["values"][:2]},
     ("payload.amplitude_kg", "disturbance.amplitude_Nm[0]")),
    ("zhang-design-space", lambda ax: {**ax, "values": ax["values"][:2]},
     ("controller.p_per_s[0]", "controller.omega_n_rad_s[0]")),
])
def test_larger_examples_on_fewer_points(name, shrink, axes, cluster, tmp_path):
    import tomllib

    doc = tomllib.loads((EXAMPLES / f"{name}.toml").read_text())
    doc["axis"] = [shrink(a) for a in doc["axis"]]
    spec = sweeps.read_spec(doc, base_dir=EXAMPLES)
    res = run(spec, tmp_path / "res", cluster)
    assert res["complete"] and res["n_runs"] in (16, 64)
    s = sweeps.summarize(tmp_path / "res", axes=axes)
    met = []
    for row in spec.rows(0, spec.n_runs):  # one by one: run_batch stops at a design without a solution
        try:
            met.append(spec.base.with_(row).run().metrics["requirement_met"])
        except ScarapidError:
            met.append(False)
    assert s["data"]["feasible"]["runs"] == sum(met)
    assert s["data"]["failed_runs"] == res["failed_runs"]
    assert set(s["figures"]) == {"heatmap.png", "feasibility.png"}
