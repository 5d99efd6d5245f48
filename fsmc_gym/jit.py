"""The one compiler decorator of the project: numba's ``njit``, configured once.

Every hot function (the arm's terms, the integrator, the episode's rules, the controllers' laws) is
a plain Python function of floats, named tuples and numpy arrays, decorated with :data:`kernel`.
numba compiles it on first use and caches the machine code beside the source (``cache=True``);
where that folder is not writable (a wheel installed read-only) numba keeps the code in memory and
says nothing, so the package still works. The source stays the readable truth: with the
environment variable ``NUMBA_DISABLE_JIT=1`` (set by mutation testing and coverage) the very same
functions run as Python.

Options, and why:

* ``error_model="numpy"``: a float division by zero gives ``inf``/``nan`` as in numpy (never a
  ``ZeroDivisionError`` from inside the dynamics); a state that blows up is caught by the episode's
  state bound.
* no ``fastmath``: IEEE semantics, so compiled results equal the Python ones to the last bit where
  the two call the same ``libm`` (``cos``, ``sin``, ``exp``, ``tanh``).
"""

from __future__ import annotations

from numba import njit, prange

__all__ = ["kernel", "prange"]



def kernel(func=None, **options):
    """``@kernel`` or ``@kernel(parallel=True)``: compile the plain function ``func`` with numba (see
    the module docstring); ``options`` go to ``njit`` (``parallel=True`` for a batch loop over
    :data:`prange`).

    numba looks for a writable cache folder when the function is decorated (beside the source, then
    the user's cache folder); where there is none it refuses ``cache=True``, and the function is
    compiled in memory instead, at its first call in each process."""
    if func is None:
        return lambda f: kernel(f, **options)
    try:
        return njit(cache=True, error_model="numpy", **options)(func)
    except RuntimeError:  # "cannot cache function ...: no locator available"
        return njit(error_model="numpy", **options)(func)
