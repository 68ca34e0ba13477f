"""Running a sweep: chunks of compiled batches as Dask tasks, each finished chunk one Parquet file.

The client (this process) validates the spec, takes the results directory's
lock, runs the base scenario once to learn the metric and signal layout,
writes ``_sweep.json``, and submits the
chunks not yet on disk to a Dask distributed cluster: a ``LocalCluster`` of
worker processes sized to the machine by default, or an existing scheduler.
Each task (:func:`run_chunk`) builds its runs from the base scenario and
their overrides and runs them through the same compiled batch as
:func:`scarapid.run_batch`, so every row equals a serial ``run_batch`` of the
same point bit for bit. The client writes each finished chunk atomically
(workers need no shared filesystem); an interrupted sweep keeps every chunk
written so far, and running it again computes only the rest.
"""

from __future__ import annotations

import json
import logging
import math
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, TypeAlias, TypedDict, cast

import numpy as np

from scarapid import _sigint
from scarapid._build import DIGEST
from scarapid._io import check_out_dir
from scarapid._typing import FloatArray, JSONDict
from scarapid.errors import ParameterError, ScarapidError
from scarapid.scenario import Scenario, ScenarioResult
from scarapid.scenario.core import build_variations, execute
from scarapid.scenario.loops import code_digest
from scarapid.scenario.results import controller_params, failed_metrics
from scarapid.sweeps import store
from scarapid.sweeps.layout import Layout, layout, schema_of, value_at

if TYPE_CHECKING:
    from types import FrameType

    import pyarrow as pa
    from dask.distributed import Client, Future, LocalCluster

    from scarapid.sweeps.spec import Spec

    #: what ``signal.signal`` takes and ``signal.getsignal`` gives
    _Handler: TypeAlias = Callable[[int, FrameType | None], object] | int | signal.Handlers | None

#: seconds to wait for a scheduler given with ``scheduler=`` (or ``--scheduler``)
CONNECT_TIMEOUT_S = 10.0
#: seconds a sweep waits for its workers: for a first one to join, for each to import scarapid
#: (the start-up check) and, with none left in the cluster, before it stops
WORKER_WAIT_S = 60.0
#: seconds between two looks at the cluster while chunks run
_POLL_S = 1.0


class Interrupted(KeyboardInterrupt):
    """A sweep stopped by SIGINT or SIGTERM; ``status`` tells what is on disk."""

    def __init__(self, out: Path, status: JSONDict):
        super().__init__(f"interrupted: {status['chunks_done']} of {status['n_chunks']} chunks "
                         f"({status['runs_done']} of {status['n_runs']} runs) are in {out}; "
                         "run the same command again to resume")
        self.status = status


class _Stats(TypedDict):
    """What :func:`_submit` measured."""

    runs: int
    failed_runs: int
    compute_s: list[float]
    write_s: list[float]
    wall_s: float


# ---- one chunk, on a worker ------------------------------------------------------------------
@lru_cache(maxsize=4)
def _base(doc_json: str) -> Scenario:
    return Scenario.from_mapping(json.loads(doc_json))


def run_chunk(base_json: str, first_run: int, rows: list[dict[str, object]], columns: Layout, n_threads: int,
              digest: str, signal_every: int = 1) -> tuple[pa.Table, float]:
    """Run one chunk of a sweep (on a worker); returns (pyarrow Table, seconds spent).

    Parameters
    ----------
    base_json : str
        The resolved base scenario as JSON (``Scenario.to_mapping``).
    first_run : int
        Index of the chunk's first run in the sweep.
    rows : list of dict
        The overrides of each run.
    columns : dict
        The column layout (:func:`layout`).
    n_threads : int
        Threads of the compiled batch.
    digest : str
        The client's digest of the compiled code the base scenario runs (``Spec.code_digest``: the
        generated code's, and the cache key of a closed loop built on demand); a worker with other
        compiled code refuses.
    signal_every : int
        Keep every k-th output time of the signals.
    """
    import pyarrow as pa  # heavy: imported when a chunk builds its table

    t0 = time.perf_counter()
    if digest.partition("+")[0] != DIGEST:
        raise ScarapidError(
            f"this worker's scarapid has generated code {DIGEST[:12]}..., the client's {digest[:12]}..."
        )
    base = _base(base_json)
    here = code_digest(base.plan.rhs)  # a closed loop built on demand: built or loaded here, from its cache
    if here != digest:
        short = {d: "+".join(f"{part[:12]}..." for part in d.split("+")) for d in (here, digest)}
        raise ScarapidError(
            f"this worker runs the closed loop with compiled code {short[here]}, the client with {short[digest]} "
            "(after the '+': the cache key of a loop built on demand, from the codegen and engine sources, the "
            "version and the compiler); install the same build, codegen and compiler on every worker"
        )
    scenarios: list[Scenario] = []
    where: list[int] = []
    metrics: list[JSONDict | None] = [None] * len(rows)  # each run's, filled below
    for i, made in enumerate(build_variations(base, rows)):  # as run_batch builds them
        if isinstance(made, ScarapidError):  # an invalid combination of values: a failed run, not a failed sweep
            metrics[i] = failed_metrics(str(made))
        else:
            scenarios.append(made)
            where.append(i)
    results: list[ScenarioResult | None] = [None] * len(rows)
    run_scenarios: list[Scenario | None] = [None] * len(rows)
    r: ScenarioResult | None  # a run's result (None: not run)
    if scenarios:
        res = execute(scenarios, n_threads=n_threads, on_failure="flag", signals=bool(columns["signals"]))
        for i, sc, r in zip(where, scenarios, res.results):
            results[i], metrics[i], run_scenarios[i] = r, r.metrics, sc
    arrays: dict[str, object] = {"run": np.arange(first_run, first_run + len(rows), dtype=np.int64)}
    for c in columns["coordinates"]:
        arrays[c["name"]] = [value_at(row, c["path"]) for row in rows]
    for c in columns["metrics"]:
        arrays[c["name"]] = [value_at(m, c["path"]) for m in metrics]
    gains = controller_params(run_scenarios) if columns.get("controller") else {}
    for c in columns.get("controller", []):  # the gains each run used (None: not built, or not its controller's)
        arrays[c["name"]] = gains.get(cast(str, c["path"][0]), {"values": [None] * len(rows)})["values"]
    arrays["failed"] = [cast(JSONDict, m).get("failed") for m in metrics]  # every entry is set above
    for c in columns["signals"]:
        col: list[object] = []
        for r in results:
            if r is None or not r.ok:
                col.append(None)
            elif c["path"] == ["t"]:
                col.append(r.t[::signal_every])
            else:
                s = cast(FloatArray, r.signals[cast(str, c["path"][0])])  # a signal the probe run has: set
                col.append((s if s.ndim == 1 else s[:, cast(int, c["path"][1])])[::signal_every])
        arrays[c["name"]] = col
    schema = schema_of(columns)
    table = pa.table([pa.array(arrays[f.name], type=f.type) for f in schema], schema=schema)
    return table, time.perf_counter() - t0


# ---- the client ------------------------------------------------------------------------------
def _probe(spec: Spec) -> ScenarioResult:
    """A successful run of the base scenario (or of the first runs of the sweep) for the layout."""
    why = ""
    for row in [{}, *spec.rows(0, min(8, spec.n_runs))]:
        try:
            r: ScenarioResult = execute([spec.base.with_(row)], n_threads=1, on_failure="flag", signals=True).results[0]
        except ScarapidError as exc:
            why = str(exc)
            continue
        if r.ok:
            return r
        why = r.metrics["failed"]
    raise ParameterError(f"the base scenario and the first runs of the sweep all fail ({why}): no metrics to lay out")


#: the memory :func:`max_workers` counts per local worker process, MiB: a worker with scarapid
#: loaded holds 62 MiB idle and 225 MiB after a chunk of 256 runs keeping three signals at every
#: output time (measured); the rest is headroom for larger chunks
WORKER_MEMORY_MIB = 512


def available_memory_mib() -> float:
    """The memory available to new processes now, MiB (Linux: ``MemAvailable``; else what psutil reports)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) / 1024  # kB
    except OSError:
        pass
    import psutil  # type: ignore[import-untyped]  # a dependency of dask.distributed; no stubs installed

    return float(psutil.virtual_memory().available) / 2**20


def max_workers() -> tuple[int, str]:
    """The most local worker processes allowed, and the rule that sets it (for messages).

    At most one per core (``os.cpu_count()``) and one per
    :data:`WORKER_MEMORY_MIB` of the memory available now.
    """
    cores = os.cpu_count() or 1
    mem = available_memory_mib()
    by_mem = max(1, int(mem // WORKER_MEMORY_MIB))
    if by_mem < cores:
        return by_mem, (f"{mem:.0f} MiB of memory available allows {by_mem} (one per {WORKER_MEMORY_MIB} MiB; "
                        f"this machine has {cores} cores)")
    return cores, f"this machine has {cores} cores (os.cpu_count())"


def _workers(workers: int | None, scheduler: str | None) -> int | None:
    """The local cluster's number of workers (None with a scheduler), or ParameterError."""
    if scheduler is not None:
        if workers is not None:
            raise ParameterError("give --workers or --scheduler, not both (an existing cluster has its own workers)")
        return None
    limit, why = max_workers()
    if workers is None:
        return limit
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"--workers must be a whole number >= 1, got {workers!r}")
    if workers > limit:
        raise ParameterError(f"--workers {workers} is more than {limit}: {why}")
    return workers


#: the keyword arguments of the local cluster besides its size: the scheduler, the workers and
#: the scheduler's HTTP server (the dashboard, with bokeh installed) listen on 127.0.0.1 only, the
#: HTTP server on a free port (``":0"`` alone would listen on every interface; None, on port 8787)
LOCAL_CLUSTER = {"threads_per_worker": 1, "processes": True, "host": "127.0.0.1", "dashboard_address": "127.0.0.1:0",
                 "silence_logs": logging.CRITICAL}


def _connect(n: int | None, scheduler: str | None, timeout_s: float) -> tuple[Client, LocalCluster | None, int]:
    """(client, cluster or None, compiled threads per task) for ``n`` local workers or the ``scheduler``."""
    from dask.distributed import Client, LocalCluster  # the optional dask, imported when a sweep runs

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=f"{timeout_s}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError(f"--scheduler {scheduler}: cannot connect within {timeout_s:g} s ({exc})") from None
        return client, None, 1
    n = cast(int, n)  # no scheduler: _workers gave the count
    started: list[Client | LocalCluster] = []
    try:
        # a Ctrl-C during start-up is raised once the cluster is up, below; the worker processes
        # keep SIGINT blocked: a Ctrl-C at the terminal stops the client, which shuts them down
        with _sigint.deferred():
            started.append(LocalCluster(n_workers=n, **LOCAL_CLUSTER))
            started.append(Client(started[0]))
    except BaseException:
        for x in reversed(started):
            x.close()
        raise
    client, cluster = cast("Client", started[1]), cast("LocalCluster", started[0])
    return client, cluster, max(1, (os.cpu_count() or 1) // n)


def _import_check() -> Callable[[], str]:
    """The start-up check a worker runs: import scarapid's compiled core, return its generated-code digest.

    A nested function travels to the worker by value: unpickling it imports
    nothing of scarapid (a task that refers to this module would, and a worker
    that fails to import it while it decodes a message disconnects and ends).
    """

    def check() -> str:
        import importlib

        return str(importlib.import_module("scarapid._build").DIGEST)

    return check


def _workers_now(client: Client) -> set[str]:
    """The addresses of the workers the scheduler knows now."""
    return set(client.scheduler_info(n_workers=-1)["workers"])


def _check_workers(client: Client, wait_s: float) -> None:
    """Every worker imports this scarapid before a chunk is sent, or a :class:`ScarapidError` says which does not.

    A worker that cannot import scarapid dies on its first chunk, and a
    cluster without workers would leave the sweep waiting for ever.
    """
    try:
        client.wait_for_workers(1, timeout=wait_s)
    except TimeoutError:
        raise ScarapidError(f"the Dask cluster has no worker: none joined within {wait_s:g} s") from None
    check = _import_check()
    futures = {w: client.submit(check, workers=[w], allow_other_workers=False, pure=False,
                                key=f"scarapid-import-check-{w}") for w in sorted(_workers_now(client))}
    deadline = time.monotonic() + wait_s
    try:
        while True:
            for w, f in futures.items():
                if f.status == "error":
                    exc = f.exception()
                    raise ScarapidError(f"Dask worker {w} cannot import scarapid: {type(exc).__name__}: {exc}")
                if f.status == "finished" and (digest := f.result()) != DIGEST:
                    raise ScarapidError(f"Dask worker {w} has scarapid with generated code {digest[:12]}..., "
                                        f"this process {DIGEST[:12]}...; install the same build on every worker")
            waiting = [w for w, f in futures.items() if f.status != "finished"]
            if not waiting:
                return
            gone = sorted(set(waiting) - _workers_now(client))
            if gone:
                raise ScarapidError(f"Dask worker {gone[0]} died while it imported scarapid (see its log)")
            if time.monotonic() > deadline:
                raise ScarapidError(f"Dask worker {waiting[0]} did not import scarapid within {wait_s:g} s")
            time.sleep(0.1)
    finally:
        client.cancel([f for f in futures.values() if f.status == "pending"])


def _set_signal(sig: int, handler: _Handler) -> None:
    if threading.current_thread() is threading.main_thread() and handler is not None:
        signal.signal(sig, handler)


def run(spec: Spec, out: str | os.PathLike[str], *, workers: int | None = None, scheduler: str | None = None,
        timeout_s: float = CONNECT_TIMEOUT_S, n_threads: int | None = None, force: bool = False,
        progress: bool | None = None, on_chunk: Callable[[int], object] | None = None,
        log: Callable[[str], object] | None = None, worker_wait_s: float = WORKER_WAIT_S) -> JSONDict:
    """Run a sweep into the results directory ``out``, skipping the chunks already there.

    Parameters
    ----------
    spec : Spec
        The sweep (:func:`scarapid.sweeps.read_spec`).
    out : str or path
        The results directory (created; an existing one of the same sweep is resumed).
    workers : int, optional
        Worker processes of the local cluster (default and maximum: one per
        core, and one per :data:`WORKER_MEMORY_MIB` of available memory, see :func:`max_workers`).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``) instead of a local cluster.
    timeout_s : float
        Seconds to wait for that scheduler.
    n_threads : int, optional
        Threads of each chunk's compiled batch (default: cores / workers on a
        local cluster, 1 on an existing one, whose workers run tasks in parallel).
    force : bool
        Discard the results of another sweep in ``out`` (or an unreadable
        manifest) instead of refusing; the old chunks and summary are removed.
    progress : bool, optional
        Show a progress bar on stderr (default: when stderr is a terminal).
    on_chunk : callable, optional
        ``on_chunk(chunk_id)`` after each chunk file is written.
    log : callable, optional
        ``log(message)`` for notes such as recomputed damaged chunks (default: stderr).
    worker_wait_s : float
        Seconds to wait for a first worker to join, for every worker to import
        scarapid before any chunk is sent, and, with no worker left in the
        cluster while chunks remain, before stopping.

    Returns
    -------
    dict
        Runs, chunks computed and skipped, recomputed damaged chunks, failed
        runs (``failed_runs``: of the chunks computed by this call;
        ``failed_runs_total``: of the whole dataset), elapsed seconds, runs
        per second and per-chunk timings.

    Raises
    ------
    ParameterError
        For an unusable ``out``, another sweep running into ``out`` (its lock
        is held), a different sweep in ``out`` (without ``force``), too many
        ``workers``, an unreachable scheduler; nothing is written then.
    ScarapidError
        For a cluster without workers, a worker that cannot import scarapid
        (or has other compiled code), dies or hangs doing so, a chunk that
        failed, or no worker left while chunks remain; the finished chunks stay
        on disk.
    Interrupted
        On SIGINT or SIGTERM: the finished chunks stay on disk.
    """
    log = log or (lambda msg: print(f"scarapid: {msg}", file=sys.stderr))
    out = check_out_dir(out)
    n_workers = _workers(workers, scheduler)
    created = []  # the directories the lock creates (``out`` and its missing parents), deepest first
    d = out.absolute()
    while not d.exists():
        created.append(d)
        d = d.parent
    try:
        with store.lock(out):
            return _run_locked(spec, out, n_workers, scheduler, timeout_s, n_threads, force, progress, on_chunk, log,
                               worker_wait_s)
    finally:
        for d in created:  # a sweep refused before it wrote anything leaves no directory behind
            try:
                d.rmdir()
            except OSError:
                break  # not empty: results, or another writer's


def _run_locked(spec: Spec, out: Path, n_workers: int | None, scheduler: str | None, timeout_s: float,
                n_threads: int | None, force: bool, progress: bool | None, on_chunk: Callable[[int], object] | None,
                log: Callable[[str], object], worker_wait_s: float) -> JSONDict:
    """:func:`run` with the directory's lock held."""
    t_start = time.perf_counter()
    columns = layout(spec, _probe(spec))
    new = store.manifest(spec, columns)
    try:
        old = store.read_manifest(out)
    except ParameterError:
        if not force:
            raise
        old = {}  # an unreadable or malformed manifest, discarded with --force
    if old is not None and not force:
        store.check_compatible(old, new, out)
    replace = old is not None and (old.get("spec_digest"), old.get("scenario_digest")) != (
        new["spec_digest"], new["scenario_digest"])  # only with force: checked above
    todo, damaged = (list(new["chunks"]), {}) if replace else _todo(out, new)
    stats: _Stats = {"runs": 0, "failed_runs": 0, "compute_s": [], "write_s": [], "wall_s": 0.0}
    client: Client | None = None
    cluster: LocalCluster | None = None
    threads = n_threads or 1
    term = signal.getsignal(signal.SIGTERM)
    ours = old is not None and not replace  # the manifest in ``out`` is this sweep's
    try:
        _set_signal(signal.SIGTERM, signal.default_int_handler)  # SIGTERM stops a sweep as Ctrl-C does
        if todo:
            client, cluster, threads = _connect(n_workers, scheduler, timeout_s)
            threads = n_threads if n_threads is not None else threads
            _check_workers(client, worker_wait_s)
        store.remove_partials(out)
        if replace:
            store.discard(out)
        else:
            store.migrate(out)
        if old is None or replace or store.manifest_path(out) != out / store.MANIFEST:
            store.write_manifest(out, new)
        ours = True
        for i, problem in damaged.items():
            c = new["chunks"][i]
            log(f"{out / c['file']} is damaged ({problem}); computing it again")
            (out / c["file"]).unlink()
        if todo:
            stats = _submit(cast("Client", client), spec, out, new, todo, threads, progress, on_chunk, worker_wait_s)
    except KeyboardInterrupt:
        done = store.status(out) if ours else {
            "n_chunks": spec.n_chunks, "chunks_done": 0, "n_runs": spec.n_runs, "runs_done": 0}
        raise Interrupted(out, done) from None
    finally:
        _set_signal(signal.SIGTERM, term)
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    st = store.status(out)
    elapsed = time.perf_counter() - t_start
    return {"out": str(out), "n_runs": spec.n_runs, "n_chunks": spec.n_chunks, "computed": len(todo),
            "skipped": spec.n_chunks - len(todo), "recomputed": sorted(damaged), "complete": not st["missing_chunks"],
            "failed_runs": stats["failed_runs"], "failed_runs_total": st["failed_runs"], "elapsed_s": elapsed,
            "runs_per_s": stats["runs"] / stats["wall_s"] if stats["wall_s"] > 0 else math.nan,
            "chunk_compute_s": stats["compute_s"], "chunk_write_s": stats["write_s"],
            "threads_per_task": threads}


def _todo(out: Path, man: JSONDict) -> tuple[list[JSONDict], dict[int, str]]:
    """The chunks to compute (missing or damaged) and the damaged ones {id: what is wrong}."""
    todo: list[JSONDict] = []
    damaged: dict[int, str] = {}
    for c in man["chunks"]:
        there = (out / c["file"]).exists()
        problem = store.verify_chunk(out, c, man["spec_digest"], man["columns"]) if there else "missing"
        if problem:
            todo.append(c)
            if problem != "missing":
                damaged[c["id"]] = problem
    return todo, damaged


def _submit(client: Client, spec: Spec, out: Path, man: JSONDict, todo: list[JSONDict], threads: int,
            progress: bool | None, on_chunk: Callable[[int], object] | None, wait_s: float) -> _Stats:
    """Submit ``todo`` with a bounded number of tasks in flight; write each chunk as it finishes.

    A cluster left without any worker for ``wait_s`` seconds while chunks remain
    is an error (the scheduler would hold the chunks for ever).
    """
    from dask.distributed import wait  # the optional dask, imported when a sweep runs
    from tqdm import tqdm  # the progress display, imported when a sweep runs

    base_json = json.dumps(spec.base.to_mapping(), sort_keys=True)
    digest = spec.code_digest
    columns, every = man["columns"], spec.outputs.signal_every
    meta = {"spec_digest": man["spec_digest"], "scenario_digest": man["scenario_digest"]}
    slots = max(2, 2 * sum(client.nthreads().values()))
    show = sys.stderr.isatty() if progress is None else progress
    done_runs = man["n_runs"] - sum(c["n_runs"] for c in todo)
    bar = tqdm(total=man["n_runs"], initial=done_runs, unit="run", desc="sweep", file=sys.stderr, disable=not show,
               smoothing=0.1, dynamic_ncols=True)
    stats: _Stats = {"runs": 0, "failed_runs": 0, "compute_s": [], "write_s": [], "wall_s": 0.0}
    pending = iter(todo)
    futures: dict[Future[tuple[pa.Table, float]], JSONDict] = {}

    def submit_next() -> None:
        c = next(pending, None)
        if c is None:
            return
        a = c["first_run"]
        f = client.submit(run_chunk, base_json, a, spec.rows(a, a + c["n_runs"]), columns, threads, digest, every,
                          key=f"scarapid-sweep-{man['spec_digest'][:12]}-{c['id']}", pure=False)
        futures[f] = c

    alone_since: list[float] = []  # when the cluster was first seen without a worker (empty: it has one)

    def served() -> None:
        """Called when a wait timed out: an error once the cluster has had no worker for ``wait_s``."""
        if _workers_now(client):
            alone_since.clear()
            return
        alone_since[:] = alone_since or [time.monotonic()]
        if time.monotonic() - alone_since[0] >= wait_s:
            left = sorted([c["id"] for c in futures.values()] + [c["id"] for c in pending])
            ids = ", ".join(map(str, left[:5])) + (", ..." if len(left) > 5 else "")
            raise ScarapidError(
                f"the Dask cluster has had no worker for {wait_s:g} s with {len(left)} chunk(s) still to "
                f"run ({ids}): its workers died or left (see their logs); run the same command again to resume"
            )

    def finished() -> list[Future[tuple[pa.Table, float]]]:
        """The chunks done, in submission order, once there is one."""
        while True:
            try:
                wait(list(futures), timeout=_POLL_S, return_when="FIRST_COMPLETED")
            except TimeoutError:
                served()
                continue
            return [f for f in futures if f.status != "pending"]

    def result(f: Future[tuple[pa.Table, float]]) -> tuple[pa.Table, float]:
        """A finished chunk's table, fetched from its worker (computed again elsewhere if that worker died)."""
        while True:
            try:
                return f.result(timeout=_POLL_S)
            except TimeoutError:
                served()

    t0 = time.perf_counter()
    try:
        for _ in range(slots):
            submit_next()
        while futures:
            for f in finished():
                c = futures[f]
                try:
                    table, compute_s = result(f)
                except ScarapidError:
                    raise
                except Exception as exc:  # a worker's error, or a chunk that killed workers repeatedly
                    raise ScarapidError(f"chunk {c['id']} (runs {c['first_run']}-{c['first_run'] + c['n_runs'] - 1}) "
                                        f"failed: {type(exc).__name__}: {exc}") from exc
                t1 = time.perf_counter()
                store.write_chunk(out, c["id"], table, {**meta, "chunk": c["id"]})
                stats["write_s"].append(time.perf_counter() - t1)
                stats["compute_s"].append(compute_s)
                stats["runs"] += c["n_runs"]
                stats["failed_runs"] += table.num_rows - table.column("failed").null_count
                del futures[f]
                bar.update(c["n_runs"])
                if on_chunk is not None:
                    on_chunk(c["id"])
                submit_next()
    finally:
        stats["wall_s"] = time.perf_counter() - t0
        bar.close()
        if futures:
            client.cancel(list(futures))
    return stats
