"""The one convention for "the same code on plain floats and on numpy arrays": an ``xp`` namespace.

A rule written once (the arm's mathematics in :mod:`fsmc_gym.model`, the episode's rules in
:mod:`fsmc_gym.episode`, the controllers' law in :mod:`agents.base`, the fuzzy memberships in
:mod:`agents.tsk`) is plain arithmetic (``+ - * /``, comparisons) on its arguments plus the
elementwise functions of an ``xp`` argument:

* :data:`FLOATS`: Python floats, one arm / one observation (``math``, no numpy: ~0.1 µs a call);
* :data:`ARRAYS`: numpy arrays of any shape, a batch (``numpy``, no Python loop over the batch).

Both namespaces offer the same names with the same meaning, so a function ``f(..., xp)`` run with
``FLOATS`` on the entries of a batch gives, entry by entry, what it gives with ``ARRAYS`` on the
whole batch (to the last bit where the two libraries' functions agree, as ``cos``/``sin``/``sqrt``
do on this platform; ``exp``/``tanh`` may differ by an ulp). ``where(c, a, b)`` evaluates both
branches (as numpy does), ``sign(0) = 0`` (paper erratum E7).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["ARRAYS", "FLOATS", "Floats", "Arrays"]


class Floats:
    """The elementwise functions on Python floats."""

    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    exp = staticmethod(math.exp)
    tanh = staticmethod(math.tanh)
    sqrt = staticmethod(math.sqrt)
    abs = staticmethod(abs)
    any = staticmethod(bool)
    all = staticmethod(bool)
    isfinite = staticmethod(math.isfinite)

    @staticmethod
    def sign(x: float) -> float:
        """``sgn`` with ``sgn(0) = 0`` (E7)."""
        return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)

    @staticmethod
    def clip(x: float, lo: float, hi: float) -> float:
        """``x`` limited to ``[lo, hi]`` (NaN stays NaN, as numpy's)."""
        return lo if x < lo else (hi if x > hi else x)

    @staticmethod
    def where(cond, a, b):
        return a if cond else b

    @staticmethod
    def maximum(a: float, b: float) -> float:
        return a if a >= b else b


class Arrays:
    """The same functions on numpy arrays (elementwise, broadcasting)."""

    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    exp = staticmethod(np.exp)
    tanh = staticmethod(np.tanh)
    sqrt = staticmethod(np.sqrt)
    abs = staticmethod(np.abs)
    any = staticmethod(np.any)
    all = staticmethod(np.all)
    isfinite = staticmethod(np.isfinite)
    sign = staticmethod(np.sign)
    clip = staticmethod(np.clip)
    where = staticmethod(np.where)
    maximum = staticmethod(np.maximum)


def _namespace(cls):
    """An instance holding the class's functions as its own attributes (the fastest lookup)."""
    ns = cls()
    for name, value in vars(cls).items():
        if isinstance(value, staticmethod):
            setattr(ns, name, value.__func__)
    return ns


FLOATS = _namespace(Floats)
ARRAYS = _namespace(Arrays)
