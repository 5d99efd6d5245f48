"""Reading the project's YAML config files (errors name the file) and writing its results.

The YAML reading itself is :func:`fsmc_gym.config.read_yaml` (safe, libyaml, size- and
alias-bounded, duplicate keys refused); :func:`read_mapping` is its name kept for the callers.
:func:`write_atomic` writes a result file whole or not at all, and names it when it cannot (a full
disk, ``ulimit -f``: the operating system's "File too large" names no file by itself)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from fsmc_gym.config import read_yaml


def read_mapping(path: str | Path, error: type[ValueError] = ValueError, what: str = "keys") -> dict:
    """The mapping in the YAML file ``path`` (an empty file is ``{}``); ``error`` names the file
    when it is too large, not valid YAML, has a duplicate key or an alias bomb, or its top level is
    not a mapping of ``what`` (see :func:`fsmc_gym.config.read_yaml`)."""
    return read_yaml(path, error, what)


def write_atomic(path: str | Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a uniquely named temporary file in the same folder, renamed
    into place (a killed writer leaves no half-written file, two writers never share a temporary
    name); an :class:`OSError` whose message names ``path`` when it cannot be written."""
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise OSError(exc.errno, f"cannot write {path}: {exc.strerror or exc}") from None
    except BaseException:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise


def json_default(obj):
    """``json.dumps``' ``default`` for the project's results: numpy scalars and arrays, tuples, paths."""
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, (np.ndarray, tuple)):
        return list(obj)
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serializable: {obj!r}")
