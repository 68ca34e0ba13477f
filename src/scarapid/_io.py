"""What every command returns and the one writer of its files.

A command returns a :class:`CommandResult`: its data (printed with
``--json``), its text (printed otherwise) and the files it would write, each a
name and a function that writes it. :func:`write_outputs` writes them
all-or-nothing (a new directory appears whole; into an existing one, every file
goes to a temporary name first and is renamed into place once all are written);
a failed or interrupted run leaves the previous results untouched and no
partial file, and the user's directory is never renamed or deleted.
:func:`check_out_dir` refuses an unusable target before any computation starts.
"""

from __future__ import annotations

import glob
import json
import math
import os
import secrets
import shutil
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, TypeAlias, cast

from scarapid._typing import JSONDict
from scarapid.errors import ParameterError

fcntl: ModuleType | None
try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: writers of one directory are not serialised
    fcntl = None

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: writes one file at the path it is given (what it returns is ignored)
Writer: TypeAlias = Callable[[Path], object]


@dataclass
class CommandResult:
    """Data (for ``--json``), text (for people) and the files a command writes."""

    data: JSONDict
    text: str = ""
    #: file name -> function writing that file at the path it is given
    files: dict[str, Writer] = field(default_factory=dict)
    #: what was skipped or approximated, and why (printed on stderr as "scarapid: note: ...")
    notes: list[str] = field(default_factory=list)
    #: the command line's exit code after the output (1: a check the command ran failed)
    exit_code: int = 0


def jsonable(x: object) -> Any:
    """``x`` with numpy values as Python ones and non-finite floats as None (strict JSON)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    # numpy values exist only once numpy is loaded: a command that never loads it (scarapid presets)
    # does not pay for its import here
    np = sys.modules.get("numpy")
    if np is not None:
        if isinstance(x, np.ndarray):
            return jsonable(x.tolist())
        if isinstance(x, np.bool_):
            return bool(x)
        if isinstance(x, np.integer):
            return int(x)
        if isinstance(x, np.floating):
            x = float(x)
    if isinstance(x, float):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def json_text(data: object) -> str:
    """Strict JSON text of ``data`` (indented, newline-terminated)."""
    return json.dumps(jsonable(data), indent=2, allow_nan=False) + "\n"


def json_writer(data: object) -> Writer:
    """A writer of ``data`` as a JSON file."""
    text = json_text(data)
    return lambda path: path.write_text(text)


def figure_writer(draw: Callable[[], object], dpi: int = 110) -> Writer:
    """A writer of the matplotlib figure that ``draw()`` returns (a Figure or Axes)."""

    def write(path: Path) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        import numpy as np

        fig = draw()
        fig = getattr(fig, "figure", fig)
        if isinstance(fig, np.ndarray):
            fig = fig.flat[0].figure
        fig = cast("Figure", fig)  # draw() returns a Figure, an Axes or an array of Axes
        try:
            fig.savefig(path, dpi=dpi)
        finally:
            plt.close(fig)

    return write


def check_out_dir(out: str | os.PathLike[str] | None, flag: str = "--out") -> Path:
    """``out`` as a Path that can become a results directory, or ParameterError (nothing is created)."""
    if out is None or (isinstance(out, str) and not out.strip()):
        raise ParameterError(f"{flag} needs a directory name, got {out!r}")
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise ParameterError(f"{flag} {p} exists and is not a directory")
    parent = p.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ParameterError(f"{flag} {p} lies under {parent}, which is not a directory")
    for d in (p, parent) if p.exists() else (parent,):
        if not os.access(d, os.W_OK | os.X_OK):
            raise ParameterError(f"{flag} {p}: {d} is not writable")
    return p


def write_outputs(out: str | os.PathLike[str], files: dict[str, Writer]) -> list[Path]:
    """Write ``files`` into directory ``out``, all or nothing; returns the paths written.

    A new ``out`` is built as a temporary directory beside it and renamed into place, so it
    appears whole or not at all. Into an existing ``out`` every file is first written under a
    temporary name next to its target; only when all of them are written are they renamed over
    their targets, one atomic rename each. If a writer fails (or the process is interrupted before
    the renames) no file of ``out`` has changed and no temporary entry is left. The user's
    directory is never renamed, replaced or deleted, and files this call does not write stay as
    they are. A symlinked ``out`` writes into its target; a mount point works as a plain
    directory; a symlink or mount point *inside* ``out`` on the way to a file is refused. Writers
    of one ``out`` are serialised by a lock on the directory, and temporary entries left by a
    killed writer are removed by the next one.

    Parameters
    ----------
    out : str or path-like
        The results directory (created with its parents if missing; modes from the umask).
    files : dict
        File name (relative, ``/``-separated, no ``..``) -> writer of that file at the path it is given.

    Raises
    ------
    ParameterError
        If ``out`` cannot be a results directory, a file name is not a plain relative path, or a
        file's way into ``out`` passes a symlink or a mount point, or ends at a directory.
    """
    given = check_out_dir(out)
    target = given.resolve()  # a symlinked --out writes into its target; "../self" and "." name it
    names = {name: _relative_name(name) for name in files}
    if target.parent.is_dir():
        _remove_stale_siblings(target)
    if not target.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        if _create_whole(target, files, names):
            return [given / name for name in files]
        # another writer created ``out`` meanwhile: write into it as into any existing directory
    with _locked(target):
        _write_into(target, files, names)
    return [given / name for name in files]


#: the prefix of every temporary entry of the writer (stale ones are removed by the next writer)
_TMP = ".scarapid-tmp-"


def _relative_name(name: str) -> tuple[str, ...]:
    parts = tuple(name.split("/"))
    if not name or name.startswith("/") or any(p in ("", ".", "..") or os.sep in p for p in parts):
        raise ParameterError(f"output file name {name!r} must be a plain relative path")
    return parts


@contextmanager
def _locked(directory: Path) -> Iterator[None]:
    """An exclusive lock on ``directory`` itself for the duration (blocking: writers take turns)."""
    if fcntl is None:  # pragma: no cover - no flock on this platform
        yield
        return
    fd = os.open(directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)  # releases the lock


def _try_lock(directory: Path) -> int | None:
    """A file descriptor holding ``directory``'s lock, or None if another process holds it."""
    fd = os.open(directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    if fcntl is None:  # pragma: no cover
        return fd
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        return None
    return fd


def _remove_stale_siblings(target: Path) -> None:
    """Remove the temporary directories beside ``target`` that killed writers left (nobody holds their lock)."""
    for stale in target.parent.glob(f"{glob.escape(f'.{target.name}{_TMP}')}*"):
        if stale.is_dir() and not stale.is_symlink() and not os.path.ismount(stale):
            fd = _try_lock(stale)
            if fd is not None:
                shutil.rmtree(stale, ignore_errors=True)
                os.close(fd)


def _create_whole(target: Path, files: dict[str, Writer], names: dict[str, tuple[str, ...]]) -> bool:
    """Build ``target`` as a temporary sibling, then rename it into place; False if it appeared meanwhile."""
    tmp = target.parent / f".{target.name}{_TMP}{secrets.token_hex(6)}"
    os.mkdir(tmp, 0o777)  # the umask sets the mode, as for any directory the user makes
    fd = _try_lock(tmp)
    try:
        for name, write in files.items():
            dest = tmp.joinpath(*names[name])
            dest.parent.mkdir(parents=True, exist_ok=True)
            _write(write, dest, target.joinpath(*names[name]))
        try:
            os.rename(tmp, target)
        except OSError:
            if not target.is_dir():
                raise
            moved = {name: _mover(tmp.joinpath(*names[name])) for name in files}
            with _locked(target):
                _write_into(target, moved, names)
            shutil.rmtree(tmp, ignore_errors=True)
            return False
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        if fd is not None:
            os.close(fd)
    return True


def _write(write: Writer, path: Path, shown: Path) -> None:
    """``write(path)``; an OSError that names no file (a full disk inside a library's writer) names ``shown``."""
    try:
        write(path)
    except OSError as exc:
        if exc.filename is None:
            exc.filename = str(shown)
        raise


def _mover(src: Path) -> Writer:
    return lambda path: os.replace(src, path)


def _write_into(target: Path, files: dict[str, Writer], names: dict[str, tuple[str, ...]]) -> None:
    """Write every file under a temporary name beside its target, then rename them all into place."""
    made: list[Path] = []  # directories this call created, to remove again if it fails
    staged: list[tuple[Path, Path]] = []
    cleaned: set[Path] = set()
    try:
        for name, write in files.items():
            here = target
            for part in names[name][:-1]:
                here = here / part
                if here.is_symlink() or os.path.ismount(here):
                    kind = "a symlink" if here.is_symlink() else "a mount point"
                    raise ParameterError(f"{target}: {here} is {kind}; scarapid does not write {name!r} through it")
                if not here.exists():
                    here.mkdir()
                    made.append(here)
                elif not here.is_dir():
                    raise ParameterError(f"{target}: {here} exists and is not a directory (needed for {name!r})")
            dest = here / names[name][-1]
            if dest.is_dir() and not dest.is_symlink():
                raise ParameterError(f"{target}: {dest} is a directory; scarapid would write the file {name!r} there")
            if here not in cleaned:  # once per directory, before this call stages anything there
                cleaned.add(here)
                for stale in here.glob(f"{glob.escape(_TMP)}*"):  # a killed writer's: we hold the lock
                    if stale.is_file() or stale.is_symlink():
                        stale.unlink(missing_ok=True)
            tmp = here / f"{_TMP}{secrets.token_hex(6)}-{dest.name}"  # the suffix keeps the file type
            staged.append((tmp, dest))
            _write(write, tmp, dest)
    except BaseException:
        for tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        for d in reversed(made):
            with suppress(OSError):
                d.rmdir()
        raise
    for tmp, dest in staged:
        os.replace(tmp, dest)
