"""The optional extras a command needs (``pyproject.toml``): one line naming the extra when one is missing.

``require(module, extra, what)`` imports ``module`` or raises :class:`MissingExtra`, whose message
names the command and the ``pip install 'fsmc-gym[<extra>]'`` that brings it; the CLI prints it as
one line and exits 2.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["MissingExtra", "require"]


class MissingExtra(RuntimeError):
    """An optional dependency of a command is not installed; the message names its extra."""


def require(module: str, extra: str, what: str) -> ModuleType:
    """``module`` imported, or :class:`MissingExtra` naming ``what`` (the command) and ``extra``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtra(f"{what} needs {module}, which is not installed: it comes with the {extra!r} extra, "
                           f"pip install 'fsmc-gym[{extra}]'") from None
