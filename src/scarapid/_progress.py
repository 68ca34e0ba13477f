"""Progress display of the long commands (tqdm on stderr).

The library is silent by default; the command line switches the display on
when stderr is a terminal (never into a pipe or a log file) unless
``--quiet`` is given. :func:`bar` is the one place that decides, so a
computation only says how far it is and never how that is shown.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import IO, Protocol

#: whether :func:`bar` shows anything (set by the command line through :func:`configure`)
_enabled = False


def configure(enabled: bool) -> None:
    """Switch the progress display on or off for this process.

    Parameters
    ----------
    enabled : bool
        Show progress bars on stderr.
    """
    global _enabled
    _enabled = bool(enabled)


def wanted(quiet: bool, stream: IO[str] | None = None) -> bool:
    """True if progress should be shown: not ``quiet`` and ``stream`` (default: stderr) is a terminal.

    Parameters
    ----------
    quiet : bool
        The user asked for no progress display.
    stream : file, optional
        The stream the display would go to (default: ``sys.stderr``).
    """
    stream = sys.stderr if stream is None else stream
    isatty = getattr(stream, "isatty", None)
    return not quiet and bool(isatty and isatty())


def enabled() -> bool:
    """Whether progress is currently shown."""
    return _enabled


class Progress(Protocol):
    """What :func:`bar` yields: a tqdm bar or the silent stand-in."""

    def update(self, n: int = 1) -> object:
        """Advance by ``n`` steps."""

    def set_postfix_str(self, s: str) -> object:
        """Show ``s`` beside the bar."""


class _Silent:
    """The progress object when nothing is shown: every call does nothing."""

    def update(self, n: int = 1) -> None:
        """Advance by ``n`` steps (ignored).

        Parameters
        ----------
        n : int
            Steps done.
        """

    def set_postfix_str(self, s: str) -> None:
        """Show ``s`` beside the bar (ignored).

        Parameters
        ----------
        s : str
            Text.
        """


@contextmanager
def bar(total: int | None, desc: str, unit: str = "step", force: bool = False) -> Iterator[Progress]:
    """A progress bar on stderr for ``total`` steps, or a silent stand-in when progress is off.

    Parameters
    ----------
    total : int or None
        Number of steps (None: unknown).
    desc : str
        What is being done (shown before the bar).
    unit : str
        What one step is.
    force : bool
        Show it even if the display is off (an explicit ``--progress``).
    """
    if not (_enabled or force):
        yield _Silent()
        return
    from tqdm import tqdm

    try:
        shape = os.get_terminal_size(sys.stderr.fileno())
        sized = shape.columns > 0 and shape.lines > 0
    except (OSError, ValueError, AttributeError):  # not a terminal (forced display) or no file descriptor
        sized = False
    # a terminal of unknown size reports 0 x 0, on which tqdm would draw nothing
    size = {"dynamic_ncols": True} if sized else {"ncols": 80, "nrows": 24}
    with tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, leave=False, **size) as t:
        yield t
