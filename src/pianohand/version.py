"""The installed package's version (``0.0.0`` when run from a source tree that is not installed)."""

from importlib import metadata

try:
    __version__ = metadata.version("pianohand")
except metadata.PackageNotFoundError:  # running from a source tree
    __version__ = "0.0.0"
