"""The results directory of a sweep: ``_sweep.json`` and one Parquet file per finished chunk.

The directory reads as a Parquet dataset with the standard tools as it is
(``pandas.read_parquet``, ``dask.dataframe.read_parquet``,
``pyarrow.dataset.dataset``): everything that is not a chunk has a name
starting with ``_`` or ``.``, which their discovery skips. A directory of an
earlier version (``sweep.json``, ``summary/``) is read as it is and moved to
these names by the next sweep into it (:func:`migrate`).

``_sweep.json`` records the resolved spec, its digest, the base scenario and its
digest (with the generated code's), the package version, the columns and the
chunk list; it is written once, atomically, when a sweep starts. A chunk file
``chunk-NNNNNN.parquet`` is written to a hidden temporary name beside it,
flushed to disk and renamed: it either exists whole or not at all. Its
key-value metadata names the sweep and the chunk, and its pages carry
checksums, so a file damaged from outside (truncated, overwritten) is found
by :func:`verify_chunk` and computed again on resume. A sweep holds an
exclusive lock (:func:`lock`, ``_sweep.lock``) on the directory from before it
reads the manifest until it returns: a second sweep into the same directory
is refused at once, and so is ``sweep summarize``, which holds the lock shared.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from scarapid._build import DIGEST
from scarapid._io import json_text
from scarapid._typing import JSONDict
from scarapid._version import __version__
from scarapid.errors import ParameterError
from scarapid.sweeps.layout import Layout, schema_of

fcntl: ModuleType | None
try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: sweeps into one directory are not serialised
    fcntl = None

if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa

    from scarapid.sweeps.spec import Spec

#: the manifest's file name (``_``: pyarrow's, pandas' and dask's dataset discovery skip it)
MANIFEST = "_sweep.json"
#: the manifest's name before, still read (and renamed to :data:`MANIFEST` by the next sweep)
OLD_MANIFEST = "sweep.json"
#: the default directory of ``sweep summarize`` inside the results, and its name before
SUMMARY = "_summary"
OLD_SUMMARY = "summary"
#: the lock file a running sweep holds
LOCK = "_sweep.lock"
FORMAT = 1
_UMASK = os.umask(0o022)
os.umask(_UMASK)
#: the key-value metadata entry of every chunk file
META_KEY = b"scarapid.sweep"


def chunk_name(i: int) -> str:
    """The file name of chunk ``i``."""
    return f"chunk-{i:06d}.parquet"


def manifest(spec: Spec, columns: Layout) -> JSONDict:
    """The contents of ``_sweep.json`` for ``spec`` with the column layout ``columns``."""
    chunks = []
    for i in range(spec.n_chunks):
        a, b = spec.chunk_range(i)
        chunks.append({"id": i, "file": chunk_name(i), "first_run": a, "n_runs": b - a})
    return {
        "format": FORMAT,
        "scarapid_version": __version__,
        "generated_code_digest": DIGEST,
        "spec": spec.to_mapping(),
        "spec_digest": spec.digest,
        "scenario": spec.base.to_mapping(),
        "scenario_digest": spec.scenario_digest,
        "n_runs": spec.n_runs,
        "chunk_size": spec.chunk_size,
        "columns": columns,
        "chunks": chunks,
    }


def manifest_path(out: str | os.PathLike[str]) -> Path | None:
    """The manifest file of the directory ``out`` (``_sweep.json``, else the older ``sweep.json``), or None."""
    for name in (MANIFEST, OLD_MANIFEST):
        p = Path(out) / name
        if p.exists():
            return p
    return None


def read_manifest(out: str | os.PathLike[str]) -> JSONDict | None:
    """The manifest (``_sweep.json``, or ``sweep.json`` of an earlier version) of ``out``, or None if none.

    Raises
    ------
    ParameterError
        If the file is unreadable, not JSON or not a JSON object.
    """
    p = manifest_path(out)
    if p is None:
        return None
    try:
        data: JSONDict = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ParameterError(f"{p} is not a sweep manifest ({exc}); remove it, choose another --out "
                             "or use --force") from None
    if not isinstance(data, dict) or not isinstance(data.get("chunks"), list) or "columns" not in data:
        raise ParameterError(f"{p} is not a sweep manifest (not a JSON object with chunks and columns); remove it, "
                             "choose another --out or use --force")
    return data


def no_sweep(out: str | os.PathLike[str]) -> ParameterError:
    """The error for a directory without a manifest.

    Parameters
    ----------
    out : str or os.PathLike
        The results directory that holds no sweep.
    """
    return ParameterError(f"{out} holds no sweep ({MANIFEST} is missing)")


@contextmanager
def lock(out: Path, *, shared: bool = False) -> Iterator[None]:
    """Hold the lock of the results directory ``out`` for the duration, taken without waiting.

    A sweep takes it exclusive (``out`` is created if missing); ``sweep summarize`` takes it
    shared, so summaries of one directory run side by side while no sweep can start, and none
    reads while a sweep runs. The lock is ``fcntl.flock`` on ``out/_sweep.lock``; a sweep writes
    its process id into the file, and the last holder removes it on release.

    Raises
    ------
    ParameterError
        If a sweep holds the lock (another sweep is running into ``out``) or, for the exclusive
        lock, a summary holds it; for the shared lock, if ``out`` is not a directory.
    """
    if not shared:
        out.mkdir(parents=True, exist_ok=True)
    fd = _acquire(out, shared) if fcntl is not None else None
    try:
        if fd is not None and not shared:
            os.ftruncate(fd, 0)
            os.write(fd, str(os.getpid()).encode())
        yield
    finally:
        if fd is not None:
            _release(out, fd, shared)


def _release(out: Path, fd: int, shared: bool) -> None:
    """Release the lock held by ``fd``; the last holder (the one that can take it exclusive) removes the file."""
    assert fcntl is not None
    try:
        if shared:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with suppress(OSError):  # (a reader of a directory it may not write)
            (out / LOCK).unlink(missing_ok=True)
    except BlockingIOError:
        pass  # another summary still holds it
    finally:
        os.close(fd)  # releases the lock


def _acquire(out: Path, shared: bool) -> int | None:
    """A file descriptor holding ``out``'s lock, or None for a reader of a directory it may not write."""
    assert fcntl is not None
    path = out / LOCK
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        except FileNotFoundError:
            if shared:
                raise no_sweep(out) from None
            raise
        except OSError as exc:
            if not shared or exc.errno not in (errno.EACCES, errno.EPERM, errno.EROFS):
                raise
            try:  # a directory this user may read, not write: share the lock of a sweep that runs there
                fd = os.open(path, os.O_RDONLY)
            except FileNotFoundError:
                return None  # and no sweep runs there
        try:
            fcntl.flock(fd, (fcntl.LOCK_SH if shared else fcntl.LOCK_EX) | fcntl.LOCK_NB)
        except BlockingIOError:
            problem = _held(out, fd, shared)
            os.close(fd)
            raise problem from None
        try:  # the holder before us may have removed the file between our open and our lock: take the new one
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)


def _held(out: Path, fd: int, shared: bool) -> ParameterError:
    """The error for a lock of ``out`` that another process holds (``fd``: the lock file, not locked by us)."""
    assert fcntl is not None
    path = out / LOCK
    if not shared:
        try:  # shared holders only: summaries
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            pass
        else:
            return ParameterError(f"{out}: `scarapid sweep summarize` is reading this directory (it holds {path}); "
                                  "wait for it to finish or choose another --out")
    holder = ""
    with suppress(OSError, UnicodeDecodeError):
        holder = os.pread(fd, 32, 0).decode().strip()
    pid = f" (process {holder})" if holder.isdigit() else ""
    if shared:
        return ParameterError(f"{out}: a sweep{pid} is running into this directory (it holds {path}); "
                              "summarize it when the sweep has finished")
    return ParameterError(f"{out}: another sweep{pid} is running into this directory (it holds {path}); "
                          "wait for it to finish or choose another --out")


#: the files ``sweep summarize`` writes into its directory
SUMMARY_FILES = ("summary.json", "heatmap.png", "feasibility.png")


def migrate(out: Path) -> None:
    """Move an earlier version's ``sweep.json`` and ``summary/`` in ``out`` to ``_sweep.json`` and ``_summary/``.

    Call with the directory's :func:`lock` held. A manifest whose new name already exists is left.
    """
    src, dst = out / OLD_MANIFEST, out / MANIFEST
    if src.is_file() and not dst.exists():
        with suppress(FileNotFoundError):
            os.rename(src, dst)
    migrate_summary(out)


def migrate_summary(out: Path) -> None:
    """Make ``_summary/`` the one summary of ``out``: an earlier version's ``summary/`` is renamed to it.

    If both exist, ``_summary/`` (written by this version) wins and ``summary/`` is removed, when it
    holds nothing but a summary's files (:data:`SUMMARY_FILES`); a ``summary/`` holding anything
    else is the user's and stays. Call with the directory's :func:`lock` held (shared will do).
    """
    old, new = out / OLD_SUMMARY, out / SUMMARY
    if not old.is_dir() or old.is_symlink() or os.path.ismount(old):
        return
    with suppress(FileNotFoundError):  # another summary moved or removed it meanwhile
        if not new.exists():
            os.rename(old, new)
        elif all(p.name in SUMMARY_FILES and p.is_file() and not p.is_symlink() for p in old.iterdir()):
            shutil.rmtree(old)


def check_compatible(old: JSONDict, new: JSONDict, out: str | os.PathLike[str]) -> None:
    """ParameterError unless the sweep in ``out`` (``old``) is the one described by ``new``."""
    for k, what in (("spec_digest", "spec"), ("scenario_digest", "base scenario (or the generated code)")):
        if old.get(k) != new[k]:
            raise ParameterError(
                f"{out} holds a sweep with another {what} ({k} {str(old.get(k))[:12]}... vs {new[k][:12]}...); "
                "use another --out, or --force to discard its results"
            )


def atomic_write(path: Path, write: Callable[[str], object]) -> None:
    """Call ``write(tmp)`` on a hidden temporary file beside ``path``, flush it to disk, rename it to ``path``."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.tmp-")
    os.close(fd)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual mode
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename is None:  # (pyarrow's write errors name no file)
            exc.filename = str(path)
        raise


def write_manifest(out: Path, data: JSONDict) -> None:
    """Write ``data`` as ``_sweep.json`` into the results directory ``out``, atomically."""
    text = json_text(data)
    atomic_write(out / MANIFEST, lambda p: Path(p).write_text(text, encoding="utf-8"))


def write_chunk(out: Path, i: int, table: pa.Table, meta: JSONDict) -> None:
    """Write chunk ``i`` (the pyarrow Table ``table``) into ``out`` atomically, ``meta`` in its metadata."""
    import pyarrow.parquet as pq  # heavy: imported when a sweep writes or reads its table

    table = table.replace_schema_metadata({META_KEY: json.dumps(meta, sort_keys=True).encode()})
    atomic_write(out / chunk_name(i), lambda p: pq.write_table(table, p, write_page_checksum=True))


def read_chunk(path: Path) -> pa.Table:
    """The table of one chunk file (at ``path``), its page checksums verified."""
    import pyarrow.parquet as pq  # heavy: imported when a sweep writes or reads its table

    return pq.read_table(path, page_checksum_verification=True)


def _meta(schema: pa.Schema) -> JSONDict | str:
    """The chunk's key-value metadata entry as a dict, or what is wrong with it."""
    raw = (schema.metadata or {}).get(META_KEY)
    if raw is None:
        return f"no {META_KEY.decode()} metadata"
    try:
        meta = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        return f"undecodable {META_KEY.decode()} metadata ({exc})"
    return meta if isinstance(meta, dict) else f"{META_KEY.decode()} metadata is not a JSON object"


def _check(schema: pa.Schema, rows: int, chunk: JSONDict, spec_digest: str, columns: Layout) -> str | None:
    meta = _meta(schema)
    if isinstance(meta, str):
        return meta
    if meta.get("spec_digest") != spec_digest or meta.get("chunk") != chunk["id"]:
        return "written by another sweep or for another chunk"
    want = schema_of(columns)
    if not schema.remove_metadata().equals(want):
        have, need = {f.name: f.type for f in schema}, {f.name: f.type for f in want}
        wrong = [n for n in need if have.get(n) != need[n]] + [n for n in have if n not in need]
        return f"its columns differ from the sweep's ({', '.join(wrong[:3]) or 'their order'})"
    if rows != chunk["n_runs"]:
        return f"{rows} rows instead of {chunk['n_runs']}"
    return None


def verify_chunk(out: Path, chunk: JSONDict, spec_digest: str, columns: Layout | None = None, *,
                 full: bool = True) -> str | None:
    """None if the file of ``chunk`` is whole and belongs to this sweep, else what is wrong with it.

    Parameters
    ----------
    out : Path
        The results directory.
    chunk : dict
        The chunk's entry of ``_sweep.json`` (id, first run, number of runs).
    spec_digest : str
        The sweep's digest, which the file's metadata must carry.
    columns : dict, optional
        The sweep's column layout (``_sweep.json``'s ``columns``): the file's
        schema must be its :func:`schema_of` (default: the manifest of ``out``'s).
    full : bool
        Read every page and verify its checksum (default); False reads only
        the file's footer (schema, metadata, row count).
    """
    import pyarrow.parquet as pq  # heavy: imported when a sweep writes or reads its table

    if columns is None:
        m = read_manifest(out)
        if m is None:
            raise no_sweep(out)
        columns = m["columns"]
    path = out / chunk["file"]
    try:
        if full:
            table = read_chunk(path)
            schema, rows = table.schema, table.num_rows
        else:
            md = pq.read_metadata(path)
            schema, rows = md.schema.to_arrow_schema(), md.num_rows
    except (OSError, ValueError) as exc:  # pyarrow's ArrowInvalid and ArrowIOError are OSError / ValueError
        return f"unreadable ({exc})"
    return _check(schema, rows, chunk, spec_digest, columns)


def failed_runs(path: Path) -> int:
    """The failed runs of a (verified) chunk file: from its footer's statistics of ``failed``, else its column.

    Parameters
    ----------
    path : Path
        The chunk's Parquet file.
    """
    import pyarrow.parquet as pq  # heavy: imported when a sweep writes or reads its table

    md = pq.read_metadata(path)
    j = md.schema.to_arrow_schema().get_field_index("failed")
    nulls = 0
    for g in range(md.num_row_groups):
        st = md.row_group(g).column(j).statistics
        if st is None or not st.has_null_count:
            col = pq.read_table(path, columns=["failed"]).column("failed")
            return int(len(col) - col.null_count)
        nulls += int(st.null_count)
    return int(md.num_rows) - nulls


def remove_partials(out: Path) -> None:
    """Remove temporary files that an interrupted write left behind in the results directory ``out``."""
    for p in out.glob(".chunk-*.tmp-*"):
        p.unlink(missing_ok=True)
    for name in (MANIFEST, OLD_MANIFEST):
        for p in out.glob(f".{name}.tmp-*"):
            p.unlink(missing_ok=True)


def discard(out: Path) -> None:
    """Remove the chunk files, the summary and the manifest of the sweep in ``out`` (for ``--force``)."""
    for p in out.glob("chunk-*.parquet"):
        p.unlink()
    for name in (SUMMARY, OLD_SUMMARY):
        d = out / name
        if d.is_symlink():
            d.unlink()
        elif d.is_dir():
            shutil.rmtree(d)
    for name in (MANIFEST, OLD_MANIFEST):
        (out / name).unlink(missing_ok=True)


def load(path: str | os.PathLike[str], *, kind: str = "pandas") -> pd.DataFrame | pa.Table:
    """The results of a sweep as one table, ordered by run.

    Parameters
    ----------
    path : str or path
        The sweep's results directory (``--out``).
    kind : {"pandas", "arrow"}
        A pandas DataFrame (default) or a pyarrow Table.

    Returns
    -------
    pandas.DataFrame or pyarrow.Table
        One row per finished run: ``run`` (its index in the sweep), the
        coordinates (one column per key, ``key[i]`` for list entries), the
        kept metrics (``metric[i]`` per joint, ``requirement.<criterion>``),
        ``failed`` (the reason, or null) and the kept signals (lists). Chunks
        not yet computed are absent; :func:`status` tells how many.

    Raises
    ------
    ParameterError
        If ``path`` holds no sweep, or a chunk file is damaged.
    """
    import pyarrow as pa  # heavy: imported when a sweep writes or reads its table

    if kind not in ("pandas", "arrow"):
        raise ParameterError(f"kind must be 'pandas' or 'arrow', got {kind!r}")
    out = Path(path)
    m = read_manifest(out)
    if m is None:
        raise no_sweep(out)
    tables = []
    for c in m["chunks"]:
        p = out / c["file"]
        if not p.exists():
            continue
        problem = verify_chunk(out, c, m["spec_digest"], m["columns"])
        if problem:
            raise ParameterError(f"{p}: {problem}; run the sweep again to recompute it")
        tables.append(read_chunk(p).replace_schema_metadata(None))
    if not tables:
        table = schema_of(m["columns"]).empty_table()
    else:
        table = pa.concat_tables(tables)
    return table if kind == "arrow" else table.to_pandas()


def status(path: str | os.PathLike[str]) -> JSONDict:
    """Chunks and runs of the sweep in ``path``: total, done, missing and damaged (ids), failed runs.

    A chunk counts as done when its file is there and its footer checks out
    (the sweep's metadata, its columns, its row count); one that does not is
    listed in ``damaged_chunks`` and, as the ones not on disk, in
    ``missing_chunks`` (a resume computes them). ``failed_runs`` counts the
    failed runs of the chunks done. The pages' checksums are verified by
    :func:`load` and by a resume, which read every page.
    """
    out = Path(path)
    m = read_manifest(out)
    if m is None:
        raise no_sweep(out)
    done, missing, damaged, failed = [], [], [], 0
    for c in m["chunks"]:
        p = out / c["file"]
        if not p.exists():
            missing.append(c["id"])
        elif verify_chunk(out, c, m["spec_digest"], m["columns"], full=False) is not None:
            missing.append(c["id"])
            damaged.append(c["id"])
        else:
            done.append(c)
            failed += failed_runs(p)
    return {"n_chunks": len(m["chunks"]), "chunks_done": len(done), "n_runs": m["n_runs"],
            "runs_done": sum(c["n_runs"] for c in done), "missing_chunks": missing, "damaged_chunks": damaged,
            "failed_runs": failed}
