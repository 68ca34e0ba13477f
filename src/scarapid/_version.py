"""The installed package's version, as a leaf any floor may read (``scarapid.__version__`` re-exports it)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("scarapid")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"
