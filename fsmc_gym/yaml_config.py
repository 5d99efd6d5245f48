"""Reading the project's YAML config files, with errors that name the file."""

from __future__ import annotations

from pathlib import Path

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
