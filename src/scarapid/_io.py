"""What every command returns and the one writer of its files.

A command returns a :class:`CommandResult`: its data (printed with
``--json``), its text (printed otherwise) and the files it would write, each a
name and a function that writes it. :func:`write_outputs` writes them
all-or-nothing: into a temporary directory beside the target, then one rename;
a failed or interrupted run leaves the previous results untouched and no
partial file. :func:`check_out_dir` refuses an unusable target before any
computation starts.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias, cast

import numpy as np

from scarapid._typing import JSONDict
from scarapid.errors import ParameterError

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


def jsonable(x: object) -> Any:
    """``x`` with numpy values as Python ones and non-finite floats as None (strict JSON)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, np.bool_ | bool):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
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

    Everything is written into a temporary directory beside ``out``; files
    already in ``out`` that this call does not write are carried over (as hard
    links, or copies where links are impossible); then the temporary
    directory replaces ``out``. If a writer fails (or the process is
    interrupted) the previous ``out`` is left exactly as it was.
    """
    out = check_out_dir(out)
    parent = out.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=parent, prefix=f".{out.name}.tmp-"))
    try:
        for name, write in files.items():
            target = tmp / name
            target.parent.mkdir(parents=True, exist_ok=True)
            write(target)
        if out.exists():
            _carry_over(out, tmp, set(files))
            old = Path(tempfile.mkdtemp(dir=parent, prefix=f".{out.name}.old-"))
            os.rmdir(old)
            os.replace(out, old)
            try:
                os.replace(tmp, out)
            except BaseException:
                os.replace(old, out)
                raise
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [out / name for name in files]


def _carry_over(src: Path, dst: Path, written: set[str]) -> None:
    for entry in src.iterdir():
        if entry.name in written or (dst / entry.name).exists():
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.copytree(entry, dst / entry.name, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(entry, dst / entry.name)


def _link_or_copy(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> None:
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dst, follow_symlinks=False)
