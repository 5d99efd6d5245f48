"""Reading the project's YAML config files (errors name the file) and writing its JSON results.

The YAML reading itself is :func:`fsmc_gym.config.read_yaml` (safe, libyaml, size- and
alias-bounded, duplicate keys refused); :func:`read_mapping` is its name kept for the callers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fsmc_gym.config import read_yaml


def read_mapping(path: str | Path, error: type[ValueError] = ValueError, what: str = "keys") -> dict:
    """The mapping in the YAML file ``path`` (an empty file is ``{}``); ``error`` names the file
    when it is too large, not valid YAML, has a duplicate key or an alias bomb, or its top level is
    not a mapping of ``what`` (see :func:`fsmc_gym.config.read_yaml`)."""
    return read_yaml(path, error, what)


def json_default(obj):
    """``json.dumps``' ``default`` for the project's results: numpy scalars and arrays, tuples, paths."""
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, (np.ndarray, tuple)):
        return list(obj)
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serializable: {obj!r}")
