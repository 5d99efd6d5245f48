"""A small first-order Takagi-Sugeno-Kang (TSK) fuzzy inference engine (paper eq. 35, 42, 43).

A rule reads ``if x_1 is A_1 and ... and x_n is A_n then y = a_0 + a_1 x_1 + ... + a_n x_n``
(eq. 35). Its firing strength is the product t-norm of its antecedents' membership degrees
(eq. 43) and the system's output is the strength-weighted average of the rules' outputs (eq. 42)::

    f^i(x) = prod_j mu_{A_j^i}(x_j),        y(x) = sum_i f^i(x) y^i(x) / sum_i f^i(x)

When no rule fires (``sum_i f^i = 0``) the output is undefined: :meth:`TSKSystem.evaluate` returns
NaN there together with the total strength, and the caller decides (the fuzzy SMC falls back to
its closed form, DESIGN erratum E5).

Every membership function and the engine take either plain Python floats (the single-observation
fast path, no numpy) or numpy arrays of any shape (a batch; evaluated without Python loops over
the batch). A membership function is written once, as a term function of ``x``, its constants and
the ``xp`` namespace of :mod:`fsmc_gym.elementwise` (the project's one convention for floats vs
arrays): :func:`spline_degree`, :func:`interval_degree`; :meth:`MembershipFunction.degree` calls it.
On floats the engine runs :attr:`TSKSystem.evaluate_floats`, the rules written out over those terms
by :meth:`TSKSystem._float_engine` and made flat by :func:`fsmc_gym.inline.inline_source` (no call
per rule or membership); both paths are tested equal.

Membership functions (DESIGN erratum E3: the paper's eq. 38-39 are the standard Z/S shapes only
for ``gamma = 1/2``; these are the normalized standard forms on ``[a, b]``):

* :class:`ZShaped` ``zmf(x; a, b)``: 1 for ``x <= a``, ``1 - 2((x - a)/(b - a))^2`` on
  ``[a, (a+b)/2]``, ``2((x - b)/(b - a))^2`` on ``[(a+b)/2, b]``, 0 for ``x >= b``.
* :class:`SShaped` ``smf = 1 - zmf`` on the same interval.
* :class:`Interval`: crisp, 1 on ``[lo, hi]``, 0 outside (the paper's eq. 40-41).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence, Union

import numpy as np

from fsmc_gym.elementwise import ARRAYS, FLOATS
from fsmc_gym.inline import inline_source

Value = Union[float, np.ndarray]

__all__ = ["Interval", "LinearConsequent", "MembershipFunction", "Rule", "SShaped", "TSKSystem", "ZShaped",
           "interval_degree", "spline_degree"]


def spline_degree(x, mid2, width, half, xp):
    """The Z/S spline memberships (E3): ``1/2 + half * u (2 - |u|)`` with ``u = clip((2x - mid2) / width,
    -1, 1)``, ``mid2 = a + b``, ``width = b - a``; ``half = -1/2`` gives ``zmf``, ``+1/2`` ``smf``."""
    u = xp.clip((2.0 * x - mid2) / width, -1.0, 1.0)
    return 0.5 + half * (u * (2.0 - abs(u)))


def interval_degree(x, lo, hi, xp):
    """The crisp interval (eq. 40-41): 1 on ``[lo, hi]``, bounds included, 0 outside (``xp`` unused)."""
    return 1.0 * ((x >= lo) & (x <= hi))


def _is_scalar(x) -> bool:
    return isinstance(x, (float, int)) and not isinstance(x, bool)


def _all_floats(x: Sequence) -> bool:
    """Whether every input is a Python float: the scalar fast path (ints and numpy go the array way)."""
    for v in x:
        if type(v) is not float:
            return False
    return True


class MembershipFunction:
    """A membership function ``mu(x) in [0, 1]``; ``mu(x)`` takes a float or an array."""

    def __call__(self, x: Value) -> Value:
        return self.degree(x, FLOATS) if _is_scalar(x) else self.degree(np.asarray(x, dtype=float), ARRAYS)

    def degree(self, x: Value, xp) -> Value:  # pragma: no cover - abstract
        """``mu(x)`` elementwise, with ``xp`` = :data:`~fsmc_gym.elementwise.FLOATS` or ``ARRAYS``."""
        raise NotImplementedError

    def term(self) -> tuple:
        """``(function, constants)`` with ``degree(x, xp) == function(x, *constants, xp)``; a term
        function (:mod:`fsmc_gym.inline`) is inlined by the engine's float path, any other called."""
        return self.degree, ()


@dataclass(frozen=True)
class ZShaped(MembershipFunction):
    """Standard Z-shaped (spline) membership on ``[a, b]``, ``a < b`` (E3; paper eq. 38 with
    ``a = -gamma``, ``b = gamma``): 1 below ``a``, 0 above ``b``, C1, ``zmf((a+b)/2) = 1/2``.

    Written as ``zmf = (1 - u (2 - |u|)) / 2`` with ``u = clip((2x - a - b) / (b - a), -1, 1)``:
    ``1 - 2 z^2`` for ``z = (x - a) / (b - a) <= 1/2`` and ``2 (1 - z)^2`` beyond (E3's standard
    form), and ``u (2 - |u|)`` is E4's ``phi = smf - zmf``.
    """

    a: float
    b: float
    _half = -0.5  # zmf = 1/2 - phi/2; SShaped: smf = 1/2 + phi/2

    def __post_init__(self) -> None:
        if not (math.isfinite(self.a) and math.isfinite(self.b) and self.a < self.b):
            raise ValueError(f"{type(self).__name__} needs finite a < b, got a={self.a!r}, b={self.b!r}")
        object.__setattr__(self, "_mid2", self.a + self.b)  # u = (2x - (a + b)) / (b - a)
        object.__setattr__(self, "_width", self.b - self.a)

    def degree(self, x, xp):
        return spline_degree(x, self._mid2, self._width, self._half, xp)

    def term(self) -> tuple:
        return spline_degree, (self._mid2, self._width, self._half)


@dataclass(frozen=True)
class SShaped(ZShaped):
    """Standard S-shaped membership on ``[a, b]``: ``smf = 1 - zmf`` (E3; paper eq. 39)."""

    _half = 0.5


@dataclass(frozen=True)
class Interval(MembershipFunction):
    """Crisp interval: 1 on ``[lo, hi]`` (bounds included), 0 outside (paper eq. 40-41, E5)."""

    lo: float
    hi: float

    def __post_init__(self) -> None:
        if not self.lo <= self.hi:
            raise ValueError(f"Interval needs lo <= hi, got lo={self.lo!r}, hi={self.hi!r}")

    def degree(self, x, xp):
        return interval_degree(x, self.lo, self.hi, xp)

    def term(self) -> tuple:
        return interval_degree, (self.lo, self.hi)


@dataclass(frozen=True)
class LinearConsequent:
    """A first-order TSK consequent ``y = a0 + sum_j a_j x_j`` (paper eq. 35)."""

    a0: float = 0.0
    a: tuple = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", tuple(float(v) for v in self.a))
        # the nonzero terms only: the consequents of the fuzzy SMC select one input (E4)
        object.__setattr__(self, "_terms", tuple((j, c) for j, c in enumerate(self.a) if c != 0.0))

    def __call__(self, x: Sequence[Value]) -> Value:
        y = self.a0
        for j, c in self._terms:
            y = y + c * x[j]
        return y


@dataclass(frozen=True)
class Rule:
    """``if x_1 is A_1 and ... then y = consequent(x)``; an antecedent ``None`` means "any x_j"."""

    antecedents: tuple
    consequent: LinearConsequent

    def __post_init__(self) -> None:
        object.__setattr__(self, "antecedents", tuple(self.antecedents))
        active = tuple((j, mf) for j, mf in enumerate(self.antecedents) if mf is not None)
        object.__setattr__(self, "_active", active)

    def strength(self, x: Sequence[Value]) -> Value:
        """Firing strength, the product t-norm of the membership degrees (paper eq. 43)."""
        f = 1.0
        for j, mf in self._active:
            f = f * mf(x[j])
        return f


class TSKSystem:
    """A first-order TSK system of ``rules`` over ``n_inputs`` inputs (paper eq. 35, 42, 43).

    :meth:`evaluate` takes the inputs as a sequence of ``n_inputs`` values, each a float (one
    sample) or an array (a batch, broadcast together), or one array whose last axis holds the
    inputs, and returns ``(y, total_strength)``; ``y`` is NaN where no rule fires.

    ``evaluate_floats(x)``: :meth:`evaluate` of one sample given as a tuple of ``n_inputs`` Python
    floats (unchecked), the plain-float fast path: a flat function made at construction
    (:meth:`_float_engine`) that runs the operations of the array path, on floats.
    """

    def __init__(self, rules: Sequence[Rule], n_inputs: int) -> None:
        self.rules = tuple(rules)
        self.n_inputs = int(n_inputs)
        if not self.rules:
            raise ValueError("a TSK system needs at least one rule")
        for i, rule in enumerate(self.rules):
            if len(rule.antecedents) != self.n_inputs:
                raise ValueError(f"rule {i} has {len(rule.antecedents)} antecedents, expected {self.n_inputs}")
            if len(rule.consequent.a) > self.n_inputs:
                raise ValueError(f"rule {i}'s consequent has {len(rule.consequent.a)} coefficients, "
                                 f"more than the {self.n_inputs} inputs")
        self.evaluate_floats = self._float_engine()

    def _float_engine(self):
        """The rules written out as one function of a float sample over the membership terms
        (:meth:`MembershipFunction.term`), in the array path's order of operations (eq. 42-43):
        ``f^i = 1.0 * mu_1 * ... * mu_n`` over the rule's antecedents, ``y^i = a0 + a_j x_j ...`` over
        its nonzero coefficients, ``num = 0.0 + f^1 y^1 + ...``, ``den = 0.0 + f^1 + ...``; then
        flattened by :func:`fsmc_gym.inline.inline_source`."""
        names = {"xp": FLOATS, "nan": math.nan}
        terms, lines = {}, []
        inputs = [f"x{j}" for j in range(self.n_inputs)]
        lines.append(f"    {', '.join(inputs)}{',' if self.n_inputs == 1 else ''} = x")
        num, den = ["0.0"], ["0.0"]
        for i, rule in enumerate(self.rules):
            degrees = []
            for j, mf in rule._active:
                function, constants = mf.term()
                if getattr(function, "__self__", None) is not None:  # a bound degree(): called by name
                    name = f"mu_{i}_{j}"
                    names[name] = function
                else:
                    name = function.__name__
                    terms[name] = function
                args = []
                for k, value in enumerate(constants):
                    names[f"k_{i}_{j}_{k}"] = float(value)
                    args.append(f"k_{i}_{j}_{k}")
                lines.append(f"    d_{i}_{j} = {name}(x{j}, {', '.join([*args, 'xp'])})")
                degrees.append(f"d_{i}_{j}")
            lines.append(f"    f_{i} = {' * '.join(['1.0', *degrees])}")
            names[f"a0_{i}"] = float(rule.consequent.a0)
            y = [f"a0_{i}"]
            for j, c in rule.consequent._terms:
                names[f"a_{i}_{j}"] = c
                y.append(f"a_{i}_{j} * x{j}")
            lines.append(f"    y_{i} = {' + '.join(y)}")
            num.append(f"f_{i} * y_{i}")
            den.append(f"f_{i}")
        lines.append(f"    num = {' + '.join(num)}")
        lines.append(f"    den = {' + '.join(den)}")
        lines.append("    return (num / den if den > 0.0 else nan), den")
        source = "def evaluate_floats(x):\n" + "\n".join(lines) + "\n"
        return inline_source(source, tuple(terms.values()), names, f"<TSK float engine of {len(self.rules)} rules>")

    def _inputs(self, x) -> tuple:
        if isinstance(x, np.ndarray):
            if x.shape[-1:] != (self.n_inputs,):
                raise ValueError(f"inputs have shape {x.shape}; the last axis must be {self.n_inputs}")
            return tuple(x[..., j] for j in range(self.n_inputs))
        x = tuple(x)
        if len(x) != self.n_inputs:
            raise ValueError(f"got {len(x)} inputs, expected {self.n_inputs}")
        return x

    def strengths(self, x) -> list:
        """The firing strength ``f^i(x)`` of every rule (paper eq. 43)."""
        x = self._inputs(x)
        return [rule.strength(x) for rule in self.rules]

    def evaluate(self, x):
        """``(y, sum_i f^i)`` with ``y`` the weighted average of the rule outputs (paper eq. 42)."""
        if type(x) is tuple and len(x) == self.n_inputs and _all_floats(x):
            return self.evaluate_floats(x)
        x = self._inputs(x)
        if _all_floats(x):
            return self.evaluate_floats(x)
        num = den = 0.0
        for rule in self.rules:
            f = rule.strength(x)
            num = num + f * rule.consequent(x)
            den = den + f
        num, den = np.broadcast_arrays(np.asarray(num, dtype=float), np.asarray(den, dtype=float))
        fired = den > 0.0
        y = np.divide(num, den, out=np.full(num.shape, np.nan), where=fired)
        return y, den
