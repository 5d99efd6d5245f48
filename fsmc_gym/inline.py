"""Flat copies of functions composed of small term functions: the arm's formulas written once, run fast.

:mod:`fsmc_gym.model` writes each formula of the arm once, as a small *term function*, and composes
them (``forward_dynamics`` calls ``angles``, ``mass_terms``, ``velocity_torques`` ...). In CPython a
call costs about as much as the arithmetic of a term, and the dynamics run four times per control
step, so :func:`inline` makes a flat copy of a composed function: each statement
``a, b = term(x, y)`` becomes the term's own statements, its parameters replaced by the arguments
and its locals renamed. The flat copy runs the very same operations in the same order, so it is
bitwise equal to the composition (tested), which stays the readable source.

What a term function may be: positional parameters only, a body of plain assignments ending in one
``return``, no nested function or control flow, no assignment to a parameter. Its calls to other
term functions are inlined too. A call to a term of another shape is left as a call (the result is
the same, only slower: e.g. under a mutation tester that rewrites every function); tests check that
the model's composites come out flat.
"""

from __future__ import annotations

import ast
import copy
import functools
import inspect
import itertools
import os
import textwrap
from typing import Callable

__all__ = ["NotInlinable", "inline", "inline_source"]

_counter = itertools.count()


class NotInlinable(ValueError):
    """A function is not of the shape :func:`inline` flattens."""


def _tree(func: Callable) -> ast.FunctionDef:
    try:
        tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    except (OSError, TypeError, SyntaxError) as exc:
        raise NotInlinable(f"inline: no source for {func!r}: {exc}") from None
    node = tree.body[0]
    if not isinstance(node, ast.FunctionDef):
        raise NotInlinable(f"inline: {func.__qualname__} is not a plain function")
    node.decorator_list = []
    return node


class _Rename(ast.NodeTransformer):
    def __init__(self, mapping: dict) -> None:
        self.mapping = mapping

    def visit_Name(self, node: ast.Name):
        if node.id in self.mapping:
            new = self.mapping[node.id]
            return ast.copy_location(ast.Name(new, node.ctx) if isinstance(new, str) else copy.deepcopy(new), node)
        return node


def _term_body(func: Callable, terms: dict) -> tuple[list, list, ast.expr]:
    """``(params, statements, returned expression)`` of a term function, itself flattened (a term that
    is itself an inlined composite brings its own terms)."""
    node = _flatten(_tree(func), {**getattr(func, "__inline_terms__", {}), **terms})
    args = node.args
    if args.vararg or args.kwarg or args.kwonlyargs or args.posonlyargs:
        raise NotInlinable(f"inline: term {func.__name__} must take positional parameters only")
    *body, last = node.body
    if isinstance(body[0] if body else None, ast.Expr) and isinstance(body[0].value, ast.Constant):
        body = body[1:]  # the docstring
    if not isinstance(last, ast.Return) or last.value is None:
        raise NotInlinable(f"inline: term {func.__name__} must end with one return")
    for stmt in body:
        if not isinstance(stmt, ast.Assign):
            raise NotInlinable(f"inline: term {func.__name__} may hold only assignments before its return, "
                             f"found {type(stmt).__name__} at line {stmt.lineno}")
    names = [a.arg for a in args.args]
    for stmt in body:
        rebound = {t.id for target in stmt.targets for t in ast.walk(target) if isinstance(t, ast.Name)} & set(names)
        if rebound:
            raise NotInlinable(f"inline: term {func.__name__} assigns to its parameter(s) {sorted(rebound)}")
    defaults = [None] * (len(names) - len(args.defaults)) + list(args.defaults)
    return list(zip(names, defaults)), body, last.value


def _flatten(node: ast.FunctionDef, terms: dict) -> ast.FunctionDef:
    """``node`` with its statements ``targets = term(args)`` replaced by the term's statements."""
    out = []
    for stmt in node.body:
        call = stmt.value if isinstance(stmt, ast.Assign) else None
        func = terms.get(call.func.id) if isinstance(call, ast.Call) and isinstance(call.func, ast.Name) else None
        if func is None:
            out.append(stmt)
            continue
        if call.keywords:
            raise NotInlinable(f"inline: call {call.func.id}() with keywords cannot be inlined (line {stmt.lineno})")
        try:
            params, body, value = _term_body(func, terms)
            if len(call.args) > len(params) or any(d is None for _, d in params[len(call.args):]):
                raise NotInlinable(f"inline: call {call.func.id}() at line {stmt.lineno} does not match its parameters")
        except NotInlinable:
            out.append(stmt)  # left as a call: same result
            continue
        tag = f"_{call.func.id}{next(_counter)}_"
        mapping: dict = {}
        for (name, default), arg in itertools.zip_longest(params, call.args):
            arg = default if arg is None else arg
            if isinstance(arg, (ast.Name, ast.Constant)):
                mapping[name] = arg
            else:  # an expression argument is evaluated once, as in the call
                out.append(ast.Assign([ast.Name(tag + name, ast.Store())], arg, lineno=stmt.lineno))
                mapping[name] = tag + name
        locals_ = {t.id for s in body for target in s.targets for t in ast.walk(target) if isinstance(t, ast.Name)}
        mapping.update({name: tag + name for name in locals_})
        rename = _Rename(mapping)
        out.extend(rename.visit(s) for s in body)
        out.append(ast.Assign(stmt.targets, rename.visit(value), lineno=stmt.lineno))
    node.body = out
    return node


def _split_tuple_assignments(body: list) -> list:
    """``a, b = x, y`` as ``a = x`` then ``b = y`` (no tuple built) where no target is read on the right."""
    out = []
    for stmt in body:
        if (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(stmt.targets[0], ast.Tuple)
                and isinstance(stmt.value, ast.Tuple) and len(stmt.targets[0].elts) == len(stmt.value.elts)
                and all(isinstance(t, ast.Name) for t in stmt.targets[0].elts)):
            targets = {t.id for t in stmt.targets[0].elts}
            read = {n.id for n in ast.walk(stmt.value) if isinstance(n, ast.Name)}
            if not targets & read:
                out.extend(ast.Assign([t], v, lineno=stmt.lineno) for t, v in zip(stmt.targets[0].elts, stmt.value.elts))
                continue
        out.append(stmt)
    return out


def _propagate_copies(body: list) -> list:
    """Drop ``name = _term_local`` (each assigned once) and call the local ``name`` instead."""
    counts: dict = {}
    for stmt in body:
        for target in getattr(stmt, "targets", ()):
            for t in ast.walk(target):
                if isinstance(t, ast.Name):
                    counts[t.id] = counts.get(t.id, 0) + 1
    mapping, out = {}, []
    for stmt in body:
        if (isinstance(stmt, ast.Assign) and len(stmt.targets) == 1 and isinstance(stmt.targets[0], ast.Name)
                and isinstance(stmt.value, ast.Name) and stmt.value.id.startswith("_")
                and counts.get(stmt.value.id) == 1 and counts.get(stmt.targets[0].id) == 1):
            mapping[stmt.value.id] = stmt.targets[0].id
            continue
        out.append(stmt)
    rename = _Rename(mapping)
    return [rename.visit(stmt) for stmt in out]


def _free_dead(body: list, params: set) -> list:
    """``del`` each local after its last read: on arrays the flat copy then holds no more live
    temporaries than the composition did (each term's died at its return), which keeps a step's
    working set in cache."""
    last_read: dict = {}
    assigned: set = set()
    for i, stmt in enumerate(body):
        reads = stmt.value if isinstance(stmt, (ast.Assign, ast.Return, ast.Expr)) else stmt
        for n in ast.walk(reads):
            if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load):
                last_read[n.id] = i
        for target in getattr(stmt, "targets", ()):
            assigned.update(t.id for t in ast.walk(target) if isinstance(t, ast.Name))
    out = []
    for i, stmt in enumerate(body):
        out.append(stmt)
        if isinstance(stmt, ast.Return):
            continue
        here = {t.id for target in getattr(stmt, "targets", ()) for t in ast.walk(target) if isinstance(t, ast.Name)}
        dead = sorted(n for n in assigned - params
                      if last_read.get(n) == i or (n in here and n not in last_read))
        if dead:
            out.append(ast.Delete([ast.Name(n, ast.Del()) for n in dead], lineno=stmt.lineno))
    return out


def _one_line_each(module: ast.Module) -> ast.Module:
    """Every node on its own first line (``end_lineno = lineno``): statements spliced from terms of
    several sources (a term that is itself a composite) carry line numbers that need not nest."""
    for n in ast.walk(module):
        if hasattr(n, "lineno") and n.lineno is not None:
            n.end_lineno, n.col_offset, n.end_col_offset = n.lineno, 0, 0
    return module


def _compile(node: ast.FunctionDef, terms: dict, namespace: dict, filename: str) -> Callable:
    """The flat copy of ``node`` (its calls of ``terms`` inlined) compiled with globals ``namespace``."""
    node = _flatten(node, terms)
    params = {a.arg for a in node.args.args}
    node.body = _free_dead(_propagate_copies(_split_tuple_assignments(node.body)), params)
    module = _one_line_each(ast.fix_missing_locations(ast.Module([node], type_ignores=[])))
    local: dict = {}
    exec(compile(module, filename, "exec"), namespace, local)
    flat = local[node.name]
    flat.__inline_terms__ = terms
    return flat


def inline(*functions: Callable) -> Callable:
    """Decorator: the flat copy of a function whose statements ``targets = term(...)`` call one of the
    term ``functions`` (by name).

    The copy keeps the original's name, docstring and globals; ``copy.__wrapped__`` is the original.
    """
    terms = {f.__name__: f for f in functions}

    def decorate(func: Callable) -> Callable:
        if os.environ.get("MUTANT_UNDER_TEST") is not None:  # under mutmut (tools/mutation.py) every function
            return func  # is a trampoline to its mutants: run the composition, the readable source
        try:
            flat = _compile(_tree(func), terms, func.__globals__, f"<inlined {func.__module__}.{func.__qualname__}>")
        except NotInlinable:
            return func
        return functools.wraps(func)(flat)

    return decorate


def inline_source(source: str, terms: tuple, namespace: dict, filename: str) -> Callable:
    """The flat copy of the one function defined by ``source`` (a composite written by a program, e.g.
    a fuzzy system's rules over their membership terms), its calls of ``terms`` inlined, with globals
    ``namespace``. Under mutmut, or if a term is not of the inlinable shape, the composition itself."""
    node = ast.parse(source).body[0]
    if not isinstance(node, ast.FunctionDef):
        raise NotInlinable(f"inline_source: {filename} does not define a function")
    namespace = {**namespace, **{f.__name__: f for f in terms}}
    if os.environ.get("MUTANT_UNDER_TEST") is None:
        try:
            return _compile(copy.deepcopy(node), {f.__name__: f for f in terms}, namespace, filename)
        except NotInlinable:
            pass
    local: dict = {}
    exec(compile(ast.Module([node], type_ignores=[]), filename, "exec"), namespace, local)
    return local[node.name]
