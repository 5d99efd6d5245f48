"""A column of the board's tables: its header, the text of a cell and the key it sorts by.

``leaderboard.md`` prints the texts (:mod:`.report`, :mod:`.seeds`); ``leaderboard.html`` prints the same
texts and sorts on the keys (:mod:`.webpage`), so both show one table."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["BoardColumn", "finite"]


@dataclass(frozen=True)
class BoardColumn:
    """``text(entry)`` is a cell as shown; ``key(entry)`` what the HTML page sorts it by (a number,
    ``None`` for no value, sorted last, or a string); ``unit`` the display unit the header names;
    ``overall_only``: shown on the overall (``"all"``) table only (the bootstrap intervals' columns)."""

    header: str
    text: Callable[[dict], str]
    key: Callable[[dict], Any]
    unit: str = ""
    overall_only: bool = False

    def cell(self, entry: dict) -> tuple[str, Any]:
        """``(text, sort key)`` of one entry."""
        return self.text(entry), self.key(entry)


def finite(value: Any) -> float | None:
    """``value`` as a float when it is a finite number, else ``None`` (a cell without a value)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value) if math.isfinite(value) else None
