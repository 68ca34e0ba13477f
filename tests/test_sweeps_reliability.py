"""Sweeps under concurrency, interruption and damage, on a real Dask LocalCluster (one worker).

Each test reproduces a reported defect: two sweeps into one directory both
"complete"; a Ctrl-C during the cluster's start-up dropped; the dashboard
listening on every interface; any --workers count accepted; a chunk with
damaged schema or metadata trusted (or crashing the resume); the resume
message counting this call's failures only; --force stopping at a broken
manifest and leaving the summary; the results directory unreadable by
pandas, dask and pyarrow as a Parquet dataset; ``sweep summarize`` reading
while a sweep runs; a full disk reported without the file; an earlier
``summary/`` left beside the new ``_summary/``.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path

import numpy as np
import psutil
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import scarapid
from scarapid import sweeps
from scarapid.cli import main
from scarapid.errors import ParameterError, ScarapidError
from scarapid.sweeps import runner, store
from scarapid.sweeps.store import chunk_name

pytestmark = [pytest.mark.slow, pytest.mark.outside_core]

#: the scarapid under test, for the subprocesses
SRC = str(Path(scarapid.__file__).resolve().parent.parent)


@pytest.fixture(scope="module")
def cluster():
    import logging

    from dask.distributed import Client, LocalCluster

    cl = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", silence_logs=logging.CRITICAL)
    client = Client(cl)
    try:
        yield cl
    finally:
        client.close()
        cl.close()


def run(spec, out, cluster, **kw):
    return sweeps.run(spec, out, scheduler=cluster.scheduler_address, progress=False, **kw)


#: 2 x 6 runs in chunks of 3; every KD2 = -5 run diverges (6 failed runs)
SMALL = {"scenario": "zhang", "chunk_size": 3, "axis": [
    {"key": "controller.KD[1]", "values": [0.076, -5.0]},
    {"key": "payload.mass_kg", "linspace": [0.0, 4.0, 6]}]}


@pytest.fixture(scope="module")
def small(cluster, tmp_path_factory):
    spec = sweeps.read_spec(SMALL)
    out = tmp_path_factory.mktemp("small") / "res"
    res = run(spec, out, cluster)
    assert res["complete"] and res["computed"] == spec.n_chunks == 4
    return spec, out


def copy_of(out: Path, tmp_path: Path) -> Path:
    work = tmp_path / "res"
    shutil.copytree(out, work)
    return work


def write_spec(tmp_path: Path, n_mass: int = 50) -> Path:
    p = tmp_path / "s.toml"
    p.write_text('scenario = "zhang"\nchunk_size = 100\n[[axis]]\nkey = "controller.KP[1]"\n'
                 'linspace = [3.0, 6.0, 40]\n[[axis]]\nkey = "payload.mass_kg"\n'
                 f'linspace = [0.0, 4.0, {n_mass}]\n')
    return p


def cli(*args: str, env: dict[str, str] | None = None) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "scarapid.cli", "sweep", *args]
    env = {**os.environ, "PYTHONPATH": SRC, "OPENBLAS_NUM_THREADS": "1", **(env or {})}
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True)


# ---- 1. one sweep per results directory ------------------------------------------------------
def test_second_sweep_into_a_running_ones_directory_is_refused_at_once(cluster, tmp_path):
    spec_file, out = write_spec(tmp_path), tmp_path / "res"
    a = cli(str(spec_file), "--out", str(out), "--scheduler", cluster.scheduler_address)
    deadline = time.monotonic() + 120
    while not list(out.glob("chunk-*.parquet")):
        assert a.poll() is None and time.monotonic() < deadline, a.communicate()
        time.sleep(0.02)
    os.kill(a.pid, signal.SIGSTOP)  # the first sweep holds the directory, however slow the second is to start
    try:
        t0 = time.monotonic()
        b = cli(str(spec_file), "--out", str(out), "--scheduler", cluster.scheduler_address)
        _, err_b = b.communicate(timeout=60)
        refused_s = time.monotonic() - t0
    finally:
        os.kill(a.pid, signal.SIGCONT)
    assert b.returncode == 2, err_b
    assert err_b.count("\n") == 1 and "another sweep (process " in err_b and "is running into this directory" in err_b
    assert f"(process {a.pid})" in err_b
    _, err_a = a.communicate(timeout=180)
    assert a.returncode == 0, err_a
    st = sweeps.status(out)
    assert st["chunks_done"] == st["n_chunks"] == 20 and len(sweeps.load(out)) == 2000
    assert not (out / store.LOCK).exists()  # released and removed
    assert refused_s < 30  # at once: an import and a lock attempt, not a sweep


def test_two_sweeps_started_together_one_is_refused(cluster, tmp_path):
    spec_file, out = write_spec(tmp_path), tmp_path / "res"
    procs = [cli(str(spec_file), "--out", str(out), "--scheduler", cluster.scheduler_address) for _ in range(2)]
    results = [(p.wait(timeout=180), p.communicate()[1]) for p in procs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    refused = next(err for code, err in results if code == 2)
    assert "another sweep" in refused and "is running into this directory" in refused
    st = sweeps.status(out)
    assert st["chunks_done"] == 20 and not st["damaged_chunks"]
    assert sweeps.load(out)["run"].tolist() == list(range(2000))


def test_lock_held_in_process_refuses_and_changes_nothing(small, cluster, tmp_path):
    spec, out = small
    work = copy_of(out, tmp_path)
    before = {p.name: p.read_bytes() for p in work.iterdir()}
    with store.lock(work), pytest.raises(ParameterError, match="another sweep .* is running"):
        run(spec, work, cluster)
    assert {p.name: p.read_bytes() for p in work.iterdir()} == before


def test_summarize_shares_the_lock_and_is_refused_while_a_sweep_runs(small, cluster, tmp_path, capsys):
    spec, out = small
    work = copy_of(out, tmp_path)
    before = {p.name: p.read_bytes() for p in work.iterdir()}
    with store.lock(work):  # a sweep running into the directory
        assert main(["sweep", "summarize", str(work)]) == 2
        err = capsys.readouterr().err
        with pytest.raises(ParameterError, match="a sweep .* is running into this directory"):
            sweeps.summarize(work)
    assert err.count("\n") == 1 and f"a sweep (process {os.getpid()}) is running into this directory" in err
    assert "summarize it when the sweep has finished" in err
    assert {p.name: p.read_bytes() for p in work.iterdir()} == before  # nothing written, no summary
    with store.lock(work, shared=True):  # a summary being written: others may read, no sweep may start
        assert main(["sweep", "summarize", str(work), "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["status"]["chunks_done"] == 4
        with pytest.raises(ParameterError, match=r"`scarapid sweep summarize` is reading this directory"):
            run(spec, work, cluster)
        assert (work / store.LOCK).exists()  # the inner summary left it to the outer holder
    assert not (work / store.LOCK).exists()  # the last holder removed it
    assert sorted(p.name for p in (work / store.SUMMARY).iterdir()) == ["feasibility.png", "heatmap.png",
                                                                       "summary.json"]
    assert run(spec, work, cluster)["skipped"] == 4  # and a sweep takes the directory again
    with pytest.raises(ParameterError, match="holds no sweep"):
        sweeps.summarize(tmp_path / "nowhere")
    assert not (tmp_path / "nowhere").exists()


SMALL_TOML = """scenario = "zhang"
chunk_size = 3
[[axis]]
key = "controller.KD[1]"
values = [0.076, -5.0]
[[axis]]
key = "payload.mass_kg"
linspace = [0.0, 4.0, 6]
"""


def test_a_full_disk_is_one_line_and_the_sweep_resumes_once_there_is_room(small, cluster, tmp_path, tmpfs, capsys):
    spec, ref = small
    (tmp_path / "s.toml").write_text(SMALL_TOML)
    disk = tmpfs(tmp_path / "disk", size="1m", free=12288)  # the lock and manifest fit (3 pages), no chunk does
    out = disk / "res"
    argv = ["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--scheduler", cluster.scheduler_address]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"scarapid: error: No space left on device ({out}/chunk-00000")
    assert sorted(p.name for p in out.iterdir()) == [store.MANIFEST]  # no partial chunk, no lock left
    (disk / "fill").unlink()
    res = run(spec, out, cluster)
    assert res["complete"] and res["computed"] == 4
    assert sweeps.load(out).equals(sweeps.load(ref))


# ---- 2. Ctrl-C during the local cluster's start-up --------------------------------------------
def marked_processes(marker: str) -> list[int]:
    """The processes whose environment holds ``marker`` (the sweep, its cluster, its workers)."""
    pids = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if marker.encode() in (p / "environ").read_bytes():
                    pids.append(int(p.name))
            except OSError:
                pass
    return pids


@pytest.mark.parametrize("when", ["before", "after"])
def test_sigint_during_cluster_start_up_is_acted_on(tmp_path, when):
    """SIGINT arrives while the LocalCluster starts (before its workers exist, or just after): exit 130."""
    spec_file, out = write_spec(tmp_path, 5), tmp_path / "res"
    marker = f"SCARAPID_TEST_MARK={uuid.uuid4().hex}"
    code = textwrap.dedent(f"""
        import os, signal, sys
        import dask.distributed as dd
        Base = dd.LocalCluster
        class Interrupted(Base):
            def __init__(self, *args, **kwargs):
                if {when!r} == "before":
                    os.kill(os.getpid(), signal.SIGINT)
                super().__init__(*args, **kwargs)
                if {when!r} == "after":
                    os.kill(os.getpid(), signal.SIGINT)
        dd.LocalCluster = Interrupted
        from scarapid.cli import main
        sys.exit(main(["sweep", {str(spec_file)!r}, "--out", {str(out)!r}, "--workers", "1"]))
    """)
    env = {**os.environ, "PYTHONPATH": SRC, "OPENBLAS_NUM_THREADS": "1", marker.split("=")[0]: marker.split("=")[1]}
    # (a process started in the background inherits SIGINT ignored: give it Ctrl-C's)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120,
                          preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "interrupted: 0 of 2 chunks" in proc.stderr
    deadline = time.monotonic() + 15
    while marked_processes(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert marked_processes(marker) == []  # no worker, nanny or resource tracker left behind
    assert not out.exists()  # nothing was written: the directory made for the lock is gone again


# ---- 3. the dashboard ------------------------------------------------------------------------
def test_local_cluster_listens_on_localhost_only():
    assert runner.LOCAL_CLUSTER["host"] == "127.0.0.1"
    assert runner.LOCAL_CLUSTER["dashboard_address"] == "127.0.0.1:0"
    me = psutil.Process()
    client, cl, _ = runner._connect(1, None, 10.0)
    try:
        procs = [me, *me.children(recursive=True)]
        listening = [c.laddr for p in procs for c in p.net_connections("tcp") if c.status == psutil.CONN_LISTEN]
        assert len(listening) >= 3  # the scheduler, its HTTP server, the worker and its nanny
        assert {a.ip for a in listening} == {"127.0.0.1"}, listening
    finally:
        client.close()
        cl.close()


# ---- 4. --workers ----------------------------------------------------------------------------
def test_workers_bounded_by_cores_and_memory(tmp_path, monkeypatch, capsys):
    spec = sweeps.read_spec(SMALL)
    out = tmp_path / "res"
    cores = os.cpu_count()
    with pytest.raises(ParameterError, match=rf"--workers {cores + 1} is more than {cores}: .*{cores} cores"):
        sweeps.run(spec, out, workers=cores + 1, progress=False)
    monkeypatch.setattr(runner, "available_memory_mib", lambda: 1.5 * runner.WORKER_MEMORY_MIB)
    with pytest.raises(ParameterError, match=r"--workers 2 is more than 1: 768 MiB of memory available allows 1"):
        sweeps.run(spec, out, workers=2, progress=False)
    assert runner._workers(None, None) == 1  # the default follows the same rule
    for bad in (0, -1):
        with pytest.raises(ParameterError, match="--workers must be a whole number >= 1"):
            sweeps.run(spec, out, workers=bad, progress=False)
    spec_file = write_spec(tmp_path)
    assert main(["sweep", str(spec_file), "--out", str(out), "--workers", "64"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--workers 64 is more than 1" in err
    assert not out.exists()


# ---- 6. damaged schema or metadata -----------------------------------------------------------
def rewrite(path: Path, table: pa.Table) -> None:
    pq.write_table(table, path, write_page_checksum=True)


def test_damaged_schema_or_metadata_is_recomputed(small, cluster, tmp_path, capsys):
    spec, out = small
    work = copy_of(out, tmp_path)
    before = {p.name: p.read_bytes() for p in work.glob("chunk-*.parquet")}
    t0 = pq.read_table(work / chunk_name(0))
    meta = t0.schema.metadata
    rewrite(work / chunk_name(0), t0.rename_columns(["J" if n == "J_mm2" else n for n in t0.column_names])
            .replace_schema_metadata(meta))  # a column renamed, the sweep's metadata intact
    t1 = pq.read_table(work / chunk_name(1))
    rewrite(work / chunk_name(1), t1.replace_schema_metadata({store.META_KEY: b"\xff\xfe{"}))  # not UTF-8
    t2 = pq.read_table(work / chunk_name(2))
    rewrite(work / chunk_name(2), t2.replace_schema_metadata({store.META_KEY: b"[1, 2]"}))  # not an object
    t3 = pq.read_table(work / chunk_name(3))
    own = meta | {store.META_KEY: meta[store.META_KEY].replace(b'"chunk": 0', b'"chunk": 3')}
    narrowed = t3.schema.set(t3.schema.get_field_index("J_mm2"), pa.field("J_mm2", pa.float32()))
    rewrite(work / chunk_name(3), t3.cast(narrowed).replace_schema_metadata(own))  # a column's type changed
    st = sweeps.status(work)
    assert st["chunks_done"] == 0 and st["runs_done"] == 0
    assert st["damaged_chunks"] == st["missing_chunks"] == [0, 1, 2, 3]
    with pytest.raises(ParameterError, match="chunk-000000.parquet: its columns differ from the sweep's .*J_mm2"):
        sweeps.load(work)
    notes: list[str] = []
    res = run(spec, work, cluster, log=notes.append)
    assert res["recomputed"] == [0, 1, 2, 3] and res["computed"] == 4
    assert "undecodable scarapid.sweep metadata" in notes[1] and "is not a JSON object" in notes[2]
    assert "J_mm2" in notes[3]
    assert {p.name: p.read_bytes() for p in work.glob("chunk-*.parquet")} == before
    assert sweeps.status(work)["chunks_done"] == 4


def test_resume_message_counts_the_datasets_failures(small, cluster, tmp_path, capsys):
    spec, out = small
    work = copy_of(out, tmp_path)
    (work / chunk_name(3)).unlink()  # runs 9-11: KD2 = -5, all three fail
    spec_file = tmp_path / "s.toml"
    spec_file.write_text('scenario = "zhang"\nchunk_size = 3\n[[axis]]\nkey = "controller.KD[1]"\n'
                         'values = [0.076, -5.0]\n[[axis]]\nkey = "payload.mass_kg"\nlinspace = [0.0, 4.0, 6]\n')
    args = ["sweep", str(spec_file), "--out", str(work), "--scheduler", cluster.scheduler_address]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert f"1 computed, 3 already in {work}; 6 failed runs in the dataset (3 of them computed now)" in text
    assert main([*args, "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["computed"] == 0 and res["failed_runs"] == 0 and res["failed_runs_total"] == 6
    assert main(args) == 0
    assert f"0 computed, 4 already in {work}; 6 failed runs in the dataset;" in capsys.readouterr().out
    assert sweeps.status(work)["failed_runs"] == int(sweeps.load(work)["failed"].notna().sum()) == 6


# ---- 7. --force ------------------------------------------------------------------------------
@pytest.mark.parametrize("manifest", [b"\x00\x01 not json", b"[1, 2, 3]", b'"a string"', b'{"format": 1}'])
def test_force_discards_a_broken_manifest_and_the_summary(small, cluster, tmp_path, manifest):
    spec, out = small
    work = copy_of(out, tmp_path)
    assert main(["sweep", "summarize", str(work)]) == 0
    assert (work / store.SUMMARY / "summary.json").exists()
    (work / store.OLD_SUMMARY).mkdir()  # an earlier version's summary too
    (work / store.OLD_SUMMARY / "summary.json").write_text("{}")
    (work / store.MANIFEST).write_bytes(manifest)
    before = {p.name for p in work.iterdir()}
    with pytest.raises(ParameterError, match="is not a sweep manifest .*--force"):
        run(spec, work, cluster)
    assert {p.name for p in work.iterdir()} == before
    res = run(spec, work, cluster, force=True)
    assert res["computed"] == 4 and res["complete"]
    assert sorted(p.name for p in work.iterdir()) == [store.MANIFEST, *(chunk_name(i) for i in range(4))]
    assert sweeps.load(work)["run"].tolist() == list(range(12))


def test_force_with_another_spec_removes_the_summary(small, cluster, tmp_path):
    spec, out = small
    work = copy_of(out, tmp_path)
    assert main(["sweep", "summarize", str(work)]) == 0
    other = sweeps.read_spec({**SMALL, "axis": SMALL["axis"][1:]})
    res = run(other, work, cluster, force=True)
    assert res["computed"] == 2
    assert sorted(p.name for p in work.iterdir()) == [store.MANIFEST, chunk_name(0), chunk_name(1)]


# ---- 8. the results directory is a Parquet dataset -------------------------------------------
def read_with_standard_tools(path: Path):
    import dask.dataframe as dd
    import pandas as pd
    import pyarrow.dataset as ds

    return (pd.read_parquet(path), dd.read_parquet(path).compute(), ds.dataset(path, format="parquet").to_table())


def test_results_directory_reads_as_a_parquet_dataset(small, tmp_path):
    spec, out = small
    work = copy_of(out, tmp_path)
    assert main(["sweep", "summarize", str(work)]) == 0  # the summary inside the results, by default
    assert sorted(p.name for p in (work / "_summary").iterdir()) == ["feasibility.png", "heatmap.png",
                                                                     "summary.json"]
    want = sweeps.load(work)
    pdf, ddf, table = read_with_standard_tools(work)
    for df in (pdf, ddf.reset_index(drop=True), table.to_pandas()):
        df = df.sort_values("run").reset_index(drop=True)
        assert df.columns.tolist() == want.columns.tolist()
        assert df["run"].tolist() == list(range(12))
        np.testing.assert_array_equal(df["J_mm2"].to_numpy(), want["J_mm2"].to_numpy())
        assert df["failed"].notna().sum() == 6


def test_earlier_layout_is_read_then_moved_out_of_the_datasets_way(small, cluster, tmp_path, capsys):
    spec, out = small
    work = copy_of(out, tmp_path)
    (work / chunk_name(2)).unlink()
    (work / store.MANIFEST).rename(work / "sweep.json")  # the names of an earlier version
    (work / "summary").mkdir()
    (work / "summary" / "summary.json").write_text("{}")
    with pytest.raises(Exception, match="magic bytes|Parquet"):  # what the earlier layout did to the readers
        read_with_standard_tools(work)
    assert sweeps.status(work)["chunks_done"] == 3 and len(sweeps.load(work)) == 9  # read as it is
    res = run(spec, work, cluster)
    assert res["computed"] == 1 and res["skipped"] == 3
    assert sorted(p.name for p in work.iterdir()) == ["_summary", store.MANIFEST, *(chunk_name(i) for i in range(4))]
    assert (work / "_summary" / "summary.json").read_text() == "{}"
    assert len(read_with_standard_tools(work)[0]) == 12
    # a summary of an earlier version alone, without a sweep run since: summarize moves it
    work2 = copy_of(out, tmp_path / "2")
    (work2 / "summary").mkdir()
    (work2 / "summary" / "old.txt").write_text("x")
    assert main(["sweep", "summarize", str(work2)]) == 0
    assert not (work2 / "summary").exists() and (work2 / "_summary" / "old.txt").exists()
    assert len(read_with_standard_tools(work2)[2]) == 12
    # both an earlier summary and a new one: the new one wins and the old one goes (it used to stay)
    (work2 / "summary").mkdir()
    (work2 / "summary" / "summary.json").write_text("{}")
    (work2 / "summary" / "heatmap.png").write_bytes(b"old")
    assert main(["sweep", "summarize", str(work2)]) == 0
    assert not (work2 / "summary").exists() and (work2 / "_summary" / "heatmap.png").read_bytes() != b"old"
    (work / "summary").mkdir()
    (work / "summary" / "summary.json").write_text("{}")
    run(spec, work, cluster)  # a sweep into it does the same
    assert not (work / "summary").exists() and (work / "_summary" / "summary.json").read_text() == "{}"
    (work / "summary").mkdir()
    (work / "summary" / "notes.txt").write_text("mine")  # not a summary's file: the user's, left alone
    run(spec, work, cluster)
    assert (work / "summary" / "notes.txt").read_text() == "mine"


# ---- 9. workers that die: an error naming the cause, not a wait for ever --------------------------
class Scheduler:
    """A Dask scheduler in its own process, and workers started beside it with their own environment."""

    def __init__(self, tmp_path: Path):
        self.tmp, self.procs, self.logs = tmp_path, [], []
        file = tmp_path / "scheduler.json"
        self.start("distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                   "--scheduler-file", str(file))
        deadline = time.monotonic() + 60
        while not file.exists() or not file.read_text():
            assert time.monotonic() < deadline and self.procs[0].poll() is None, "the scheduler did not start"
            time.sleep(0.05)
        time.sleep(0.2)  # (the file is written whole before the scheduler listens: both are quick)
        self.address: str = json.loads(file.read_text())["address"]

    def start(self, module: str, *args: str, path: str = SRC) -> subprocess.Popen[bytes]:
        env = {**os.environ, "PYTHONPATH": path, "OPENBLAS_NUM_THREADS": "1"}
        log = open(self.tmp / f"{module.rsplit('.', 1)[1]}-{len(self.procs)}.log", "wb")
        self.logs.append(log)
        p = subprocess.Popen([sys.executable, "-m", module, *args], env=env, stdout=log, stderr=log)
        self.procs.append(p)
        return p

    def worker(self, path: str = SRC, nanny: bool = False) -> subprocess.Popen[bytes]:
        """A worker with ``path`` as its PYTHONPATH, once the scheduler knows it."""
        from dask.distributed import Client

        with Client(self.address, timeout="30s") as c:
            before = len(c.scheduler_info(n_workers=-1)["workers"])
            p = self.start("distributed.cli.dask_worker", self.address, "--nthreads", "1", "--no-dashboard",
                           "--nanny" if nanny else "--no-nanny", path=path)
            c.wait_for_workers(before + 1, timeout=60)
        return p

    def close(self) -> None:
        for p in reversed(self.procs):
            p.terminate()
        for p in self.procs:
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        for log in self.logs:
            log.close()


@pytest.fixture
def scheduler(tmp_path):
    s = Scheduler(tmp_path)
    try:
        yield s
    finally:
        s.close()


BROKEN = {  # what the package's __init__ does on a worker whose scarapid is broken
    "raises": ("raise ImportError('this build of scarapid is broken')\n",
               r"cannot import scarapid: ImportError: this build of scarapid is broken"),
    "dies": ("import os\nos._exit(3)\n", r"died while it imported scarapid \(see its log\)"),
}


@pytest.mark.parametrize("how", list(BROKEN))
@pytest.mark.parametrize("nanny", [False, True], ids=["no nanny", "nanny"])
def test_a_worker_that_cannot_import_scarapid_is_an_error_not_a_hang(scheduler, tmp_path, how, nanny):
    """The worker's PYTHONPATH finds a broken ``scarapid`` first. A chunk sent to it killed it while the
    task was decoded, and the sweep then waited for ever for a worker; now the start-up check names it."""
    broken = tmp_path / "broken" / "scarapid"
    broken.mkdir(parents=True)
    (broken / "__init__.py").write_text(BROKEN[how][0])
    w = scheduler.worker(path=os.pathsep.join([str(broken.parent), SRC]), nanny=nanny)
    spec_file, out = write_spec(tmp_path, 5), tmp_path / "res"
    t0 = time.monotonic()
    p = cli(str(spec_file), "--out", str(out), "--scheduler", scheduler.address)
    try:
        _, err = p.communicate(timeout=90)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail(f"the sweep still waited after 90 s: {p.communicate()}")
    assert p.returncode == 2, err
    assert re.fullmatch(rf"scarapid: error: Dask worker tcp://127\.0\.0\.1:\d+ {BROKEN[how][1]}\n", err), err
    assert time.monotonic() - t0 < 60  # the import and the check, not runner.WORKER_WAIT_S
    assert not out.exists()  # refused before anything was written
    assert w.poll() is None or how == "dies"  # (a worker that raised is still there)


def test_no_worker_left_mid_sweep_stops_with_the_finished_chunks_kept(scheduler, tmp_path):
    """The only worker is killed after the first chunk: within ``worker_wait_s`` the sweep stops with an
    error naming the chunks left, and a worker started later resumes it to the serial batch's rows."""
    w = scheduler.worker()
    spec = sweeps.read_spec(SMALL)
    out = tmp_path / "res"

    def kill(chunk_id: int) -> None:
        if w.poll() is None:
            w.kill()
            w.wait()

    t0 = time.monotonic()
    with pytest.raises(ScarapidError, match=r"^the Dask cluster has had no worker for 3 s with 3 chunk\(s\) still to "
                                            r"run \(1, 2, 3\): its workers died or left \(see their logs\); run the "
                                            r"same command again to resume$"):
        sweeps.run(spec, out, scheduler=scheduler.address, progress=False, on_chunk=kill, worker_wait_s=3.0)
    assert 3.0 <= time.monotonic() - t0 < 60
    assert sweeps.status(out)["chunks_done"] == 1
    scheduler.worker()
    res = sweeps.run(spec, out, scheduler=scheduler.address, progress=False)
    assert res["complete"] and (res["computed"], res["skipped"]) == (3, 1)
    ref = scarapid.run_batch(spec.base, spec.rows(0, spec.n_runs), n_threads=1)
    t = sweeps.load(out, kind="arrow")
    assert t.column("e_tf_mm").to_pylist() == [r.metrics.get("e_tf_mm") for r in ref.results]
