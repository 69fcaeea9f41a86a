"""Files in and out: inputs read whole with one check of what the path is, outputs written
atomically (a temporary file beside the target, then one rename over it)."""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator

from pianohand.bounds import MAX_FILE_BYTES
from pianohand.errors import ConfigError


@contextmanager
def atomic_open(path: str | os.PathLike, mode: str = "w", **kwargs) -> Iterator[IO]:
    """Open a temporary file for writing; on success it replaces ``path`` in one rename,
    on error it is removed and ``path`` is left as it was."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        # mkstemp makes the file private (0600); give it the permissions open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def same_file(a: str | os.PathLike, b: str | os.PathLike) -> bool:
    """Whether two paths name one file (symlinks followed as far as they lead; a path need
    not exist)."""
    return os.path.realpath(a) == os.path.realpath(b)


def read_input(path: str | os.PathLike, what: str, fix: str, limit: int = MAX_FILE_BYTES) -> bytes:
    """The bytes of the input file ``path`` (a ``what``, e.g. 'MIDI file'), or a
    ConfigError naming the file, the problem and ``fix``: missing, a folder, a FIFO or
    device, a symlink loop, unreadable, or larger than ``limit`` bytes."""
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise ConfigError(f"{p} does not exist: {fix}") from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise ConfigError(f"{p} is a symbolic link loop, not a {what}: {fix}") from None
        raise ConfigError(f"cannot read {p} ({exc.strerror}): {fix}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ConfigError(f"{p} is a folder, not a {what}: {fix}")
    if not stat.S_ISREG(st.st_mode):
        raise ConfigError(f"{p} is not a regular file (a FIFO, socket or device), not a {what}: {fix}")
    if st.st_size > limit:
        raise ConfigError(
            f"{p} is {st.st_size / 2**20:.0f} MB: pianohand reads a {what} of at most {limit / 2**20:.0f} MB"
        )
    try:
        with open(p, "rb") as fh:
            data = fh.read(st.st_size + 1)  # a buffer of what stat said, and a byte to see it grew
            while len(data) <= limit and (more := fh.read(2**20)):
                data += more
    except OSError as exc:
        raise ConfigError(f"cannot read {p} ({exc.strerror}): {fix}") from None
    if len(data) > limit:
        raise ConfigError(f"{p} is larger than {limit / 2**20:.0f} MB: pianohand reads a {what} of at most that")
    return data


def read_text(path: str | os.PathLike, what: str, fix: str, limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of the input file ``path`` (see :func:`read_input`); a ConfigError
    when it is not UTF-8."""
    try:
        return read_input(path, what, fix, limit).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path} is not UTF-8 text (byte {exc.start} is not): {fix}") from None
