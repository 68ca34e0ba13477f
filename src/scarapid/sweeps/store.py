"""The results directory of a sweep: ``sweep.json`` and one Parquet file per finished chunk.

``sweep.json`` records the resolved spec, its digest, the base scenario and its
digest (with the generated code's), the package version, the columns and the
chunk list; it is written once, atomically, when a sweep starts. A chunk file
``chunk-NNNNNN.parquet`` is written to a hidden temporary name beside it,
flushed to disk and renamed: it either exists whole or not at all. Its
key-value metadata names the sweep and the chunk, and its pages carry
checksums, so a file damaged from outside (truncated, overwritten) is found
by :func:`verify_chunk` and computed again on resume.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from scarapid._build import DIGEST
from scarapid._io import json_text
from scarapid._typing import JSONDict
from scarapid._version import __version__
from scarapid.errors import ParameterError
from scarapid.sweeps.layout import Layout, schema_of

if TYPE_CHECKING:
    import pandas as pd
    import pyarrow as pa

    from scarapid.sweeps.spec import Spec

MANIFEST = "sweep.json"
FORMAT = 1
_UMASK = os.umask(0o022)
os.umask(_UMASK)
#: the key-value metadata entry of every chunk file
META_KEY = b"scarapid.sweep"


def chunk_name(i: int) -> str:
    """The file name of chunk ``i``."""
    return f"chunk-{i:06d}.parquet"


def manifest(spec: Spec, columns: Layout) -> JSONDict:
    """The contents of ``sweep.json`` for ``spec`` with the column layout ``columns``."""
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


def read_manifest(out: str | os.PathLike[str]) -> JSONDict | None:
    """``sweep.json`` of the directory ``out``, or None if there is none."""
    p = Path(out) / MANIFEST
    if not p.exists():
        return None
    try:
        data: JSONDict = json.loads(p.read_text(encoding="utf-8"))
        return data
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ParameterError(f"{p} is not a sweep manifest ({exc}); remove it or choose another --out") from None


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
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_manifest(out: Path, data: JSONDict) -> None:
    """Write ``data`` as ``sweep.json`` into the results directory ``out``, atomically."""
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


def verify_chunk(out: Path, chunk: JSONDict, spec_digest: str) -> str | None:
    """None if the file of ``chunk`` is whole and belongs to this sweep, else what is wrong with it.

    Parameters
    ----------
    out : Path
        The results directory.
    chunk : dict
        The chunk's entry of ``sweep.json`` (id, first run, number of runs).
    spec_digest : str
        The sweep's digest, which the file's metadata must carry.
    """
    path = out / chunk["file"]
    try:
        table = read_chunk(path)
    except OSError as exc:  # pyarrow's ArrowInvalid and ArrowIOError are OSError / ValueError
        return f"unreadable ({exc})"
    except ValueError as exc:
        return f"unreadable ({exc})"
    raw = (table.schema.metadata or {}).get(META_KEY)
    try:
        meta = json.loads(raw) if raw else {}
    except json.JSONDecodeError:
        meta = {}
    if meta.get("spec_digest") != spec_digest or meta.get("chunk") != chunk["id"]:
        return "written by another sweep or for another chunk"
    if table.num_rows != chunk["n_runs"]:
        return f"{table.num_rows} rows instead of {chunk['n_runs']}"
    return None


def remove_partials(out: Path) -> None:
    """Remove temporary files that an interrupted write left behind in the results directory ``out``."""
    for p in out.glob(".chunk-*.tmp-*"):
        p.unlink(missing_ok=True)
    for p in out.glob(f".{MANIFEST}.tmp-*"):
        p.unlink(missing_ok=True)


def discard(out: Path) -> None:
    """Remove the chunk files and the manifest of the sweep in ``out`` (for ``--force``)."""
    for p in out.glob("chunk-*.parquet"):
        p.unlink()
    (out / MANIFEST).unlink(missing_ok=True)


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
        raise ParameterError(f"{out} holds no sweep ({MANIFEST} is missing)")
    tables = []
    for c in m["chunks"]:
        p = out / c["file"]
        if not p.exists():
            continue
        problem = verify_chunk(out, c, m["spec_digest"])
        if problem:
            raise ParameterError(f"{p}: {problem}; run the sweep again to recompute it")
        tables.append(read_chunk(p).replace_schema_metadata(None))
    if not tables:
        table = schema_of(m["columns"]).empty_table()
    else:
        table = pa.concat_tables(tables)
    return table if kind == "arrow" else table.to_pandas()


def status(path: str | os.PathLike[str]) -> JSONDict:
    """Chunks and runs of the sweep in ``path``: total, on disk, missing (ids)."""
    out = Path(path)
    m = read_manifest(out)
    if m is None:
        raise ParameterError(f"{out} holds no sweep ({MANIFEST} is missing)")
    done = [c for c in m["chunks"] if (out / c["file"]).exists()]
    missing = [c["id"] for c in m["chunks"] if not (out / c["file"]).exists()]
    return {"n_chunks": len(m["chunks"]), "chunks_done": len(done), "n_runs": m["n_runs"],
            "runs_done": sum(c["n_runs"] for c in done), "missing_chunks": missing}
