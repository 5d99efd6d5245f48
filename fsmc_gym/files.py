"""Reading the project's YAML config files (errors name the file) and writing its JSON results."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml


def read_mapping(path: str | Path, error: type[ValueError] = ValueError, what: str = "keys") -> dict:
    """The mapping in the YAML file ``path`` (an empty file is ``{}``); ``error`` names the file
    when it is not valid YAML or its top level is not a mapping of ``what``."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML: {exc}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise error(f"{path}: the top level must be a mapping of {what}")
    return data


def json_default(obj):
    """``json.dumps``' ``default`` for the project's results: numpy scalars and arrays, tuples, paths."""
    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, (np.ndarray, tuple)):
        return list(obj)
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"{type(obj).__name__} is not JSON serializable: {obj!r}")
