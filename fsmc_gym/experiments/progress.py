"""The progress bars of the long commands (the board's cells, tuning's trials): tqdm when it is
installed (it comes with the ``rl`` extra) and wanted, else a bar that shows nothing."""

from __future__ import annotations

__all__ = ["progress_bar"]


def progress_bar(total: int, desc: str, unit: str, enabled: bool = True, initial: int = 0):
    """A bar with ``update(n)`` and ``close()``: tqdm's, or a silent one when disabled or without tqdm."""
    try:
        # Deferred on purpose: tqdm comes with the rl extra.
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover
        enabled = False
    if not enabled:
        return _NoProgress()
    return tqdm(total=total, initial=initial, desc=desc, unit=unit)


class _NoProgress:
    def update(self, n: int) -> None: ...

    def close(self) -> None: ...
