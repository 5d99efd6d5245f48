"""One run per output folder: the lock of the leaderboard's and of training's ``--out``.

:func:`hold_folder` holds ``<out>/.lock`` (:mod:`filelock`, an OS lock that dies with its process)
from start to end and writes the holder's pid beside it, in ``<out>/.lock.pid``, which it removes
when it lets go (a signal that stops the run lets go too: the commands turn SIGINT and SIGTERM into
exceptions). A second run into the same folder does not wait: it fails at once with ``busy``,
naming the lock file and the pid of the run holding it. A ``.lock`` or ``.lock.pid`` that is a
symbolic link is refused, never followed (its target would be truncated and overwritten).
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from filelock import FileLock, Timeout

__all__ = ["LOCK_FILES", "FolderBusy", "hold_folder"]

LOCK_FILES = (".lock", ".lock.pid")
"""The files :func:`hold_folder` keeps in the folder (not the run's outputs)."""


class FolderBusy(ValueError):
    """Another run holds the folder's lock."""


def _refuse_links(out: Path, option: str) -> None:
    for name in LOCK_FILES:
        if (out / name).is_symlink():
            raise ValueError(f"{option} {str(out)!r}: {out / name} is a symbolic link; refusing to follow it "
                             "(remove it, or write to another folder)")


def _holder(pid_file: Path) -> str:
    try:
        fd = os.open(pid_file, os.O_RDONLY | os.O_NOFOLLOW)
        with os.fdopen(fd) as fh:
            return f"pid {int(fh.read(32))}"
    except (OSError, ValueError):
        return "pid unknown"


def _write_pid(pid_file: Path) -> None:
    fd = os.open(pid_file, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_NOFOLLOW, 0o644)
    with os.fdopen(fd, "w") as fh:
        fh.write(str(os.getpid()))


@contextmanager
def hold_folder(out: Path, what: str, busy: type[Exception] = FolderBusy, error: type[Exception] = ValueError,
                option: str = "--out") -> Iterator[Path]:
    """Hold ``out``'s lock for the block (module docstring). ``what`` names the command in the busy
    message ("another <what> holds ..."); ``busy`` and ``error`` are the exception types raised when
    another run holds it or when it cannot be locked."""
    out = Path(out)
    _refuse_links(out, option)
    path = out / ".lock"
    lock = FileLock(path)
    try:
        lock.acquire(timeout=0)
    except Timeout:
        raise busy(f"another {what} holds {path} ({_holder(out / '.lock.pid')}); wait for it to end, "
                   f"or write to another {option}") from None
    except OSError as exc:
        raise error(f"{option} {str(out)!r}: cannot lock {path}: {exc.strerror or exc}") from None
    try:
        try:
            _write_pid(out / ".lock.pid")
        except OSError as exc:  # a symbolic link created since the check: O_NOFOLLOW refuses it
            raise error(f"{option} {str(out)!r}: cannot write {out / '.lock.pid'}: {exc.strerror or exc}") from None
        try:
            yield out
        finally:
            if not (out / ".lock.pid").is_symlink():
                (out / ".lock.pid").unlink(missing_ok=True)
    finally:
        lock.release()
