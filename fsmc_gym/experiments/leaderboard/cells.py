"""The leaderboard's cells: one (agent, scenario, seed) each, keyed by what it depends on, stored
on disk as soon as it is computed, and checked when read back.

A cell's *key* hashes the package version, the source of ``fsmc_gym`` and ``agents``, the agent's
gains or model files, the scenario (with the suite's horizon), the seed, the backend and the
cut-off: a cell computed by other code or another config is never reused.

On disk, in ``out/cells/``: ``<key>.json`` holds ``{"schema", "row", "trace_sha256", "sha256"}``
where ``sha256`` is the SHA-256 of the canonical JSON of ``row`` and ``trace_sha256``; the first
seed's cells also have ``<key>.npz`` (the error and torque traces for the plots), whose SHA-256 is
``trace_sha256``. Every file is written to a uniquely named temporary file in the same folder and
renamed into place, so a killed run leaves no half-written cell and two writers never share a
temporary name. :meth:`CellStore.read` recomputes nothing itself: it returns ``None`` for a
missing cell and, with a :class:`CorruptCellWarning` naming the file, for a truncated, empty,
garbage, tampered or wrong-typed one, so the run computes it again.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import tempfile
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

import agents
import fsmc_gym
from fsmc_gym.experiments.leaderboard.config import LeaderboardConfig
from fsmc_gym.files import json_default
from fsmc_gym.metrics import METRICS
from fsmc_gym.resources import model_dir
from fsmc_gym.scenario import Scenario

__all__ = ["CELL_SCHEMA", "Cell", "CellStore", "CorruptCellWarning", "agent_fingerprint", "atomic_write_bytes",
           "cells_of", "code_fingerprint", "is_stochastic", "stable_hash"]

CELL_SCHEMA = "fsmc-gym.leaderboard-cell/1"
TRACE_ARRAYS = ("t", "error", "torque")


class CorruptCellWarning(UserWarning):
    """A cell file on disk failed its check; the cell is computed again."""


@dataclass(frozen=True)
class Cell:
    """One (agent, scenario, seed) of the suite and the key of everything its result depends on."""

    agent: str
    scenario: str
    seed: int
    key: str

    def as_dict(self) -> dict:
        return asdict(self)


# ----------------------------------------------------------------------------- fingerprints
def stable_hash(obj: Any) -> str:
    """16 hex digits of the SHA-256 of ``obj``'s sorted JSON."""
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


def is_stochastic(sc: Scenario) -> bool:
    """Whether a scenario's episodes differ between seeds."""
    sensors = sc.sensors
    noise = any(v > 0 for v in sc.observation_noise.values()) or \
        any(getattr(sensors, k, 0.0) > 0 for k in ("q", "dq", "x", "dx"))
    dist = sc.disturbance.get("type") == "band_limited_noise" or bool(sc.disturbance.get("random_phase"))
    return bool(sc.randomize) or noise or dist or sc.reference.get("type") == "random"


def agent_fingerprint(agent: str, gains: dict | None = None) -> Any:
    """What an agent's behaviour depends on: its gain file (merged) or, for a learned agent, every
    file of its model folder and the fuzzy SMC's gains it may build on; for an agent from outside the
    package (:mod:`agents.external`), its module's source; and the board's ``gains`` for it, if any."""
    base = _agent_fingerprint(agent)
    return {"agent": base, "gains": gains} if gains else base


def _agent_fingerprint(agent: str) -> Any:
    if agents.is_outside(agent):
        return agents.external.fingerprint(agent)
    try:
        return agents.load_config(agent)
    except ValueError:
        pass
    root = model_dir(agent)
    files = sorted(f for f in root.rglob("*") if f.is_file() and f.suffix in (".zip", ".pkl", ".json")) \
        if root.is_dir() else []
    return {"files": {str(f.relative_to(root)): hashlib.sha256(f.read_bytes()).hexdigest()[:16] for f in files},
            "fsmc": agents.load_config("fsmc")}


def code_fingerprint() -> str:
    """A hash of the source of ``fsmc_gym`` and ``agents``: a cell computed by other code is stale."""
    digest = hashlib.sha256()
    for package in (fsmc_gym, agents):
        root = Path(package.__file__).resolve().parent
        for f in sorted(root.rglob("*.py")):
            digest.update(f"{package.__name__}/{f.relative_to(root)}".encode())
            digest.update(f.read_bytes())
    return digest.hexdigest()[:16]


def cells_of(cfg: LeaderboardConfig, code: str | None = None) -> list[Cell]:
    """Every (agent, scenario, seed) cell of the config, each with the key of what it depends on
    (deterministic scenarios: the first seed only, since every seed gives the identical episode)."""
    code = code_fingerprint() if code is None else code
    agent_keys = {agent: stable_hash(agent_fingerprint(agent, cfg.agent_gains.get(agent)))  # model files read once
                  for agent in cfg.agents}
    cells = []
    for scenario_name in cfg.scenarios:
        sc = cfg.scenario(scenario_name)
        seeds = cfg.seeds if is_stochastic(sc) else cfg.seeds[:1]
        sc_key = stable_hash(asdict(sc))
        for agent in cfg.agents:
            for seed in seeds:
                key = stable_hash([fsmc_gym.__version__, code, agent, agent_keys[agent], scenario_name, sc_key, seed,
                                   cfg.backend, cfg.cutoff_hz])
                cells.append(Cell(agent, scenario_name, seed, key))
    return cells


# ----------------------------------------------------------------------------- storage
def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a uniquely named temporary file in the same folder."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _canonical(obj: Any) -> bytes:
    return json.dumps(obj, sort_keys=True, default=json_default, separators=(",", ":")).encode()


class _Corrupt(Exception):
    """Why a cell file failed its check (internal to :meth:`CellStore.read`)."""


class CellStore:
    """The cells folder of one leaderboard output folder."""

    def __init__(self, directory: str | Path, first_seed: int) -> None:
        self.directory = Path(directory)
        self.first_seed = first_seed

    def json_path(self, cell: Cell) -> Path:
        return self.directory / f"{cell.key}.json"

    def trace_path(self, cell: Cell) -> Path:
        return self.directory / f"{cell.key}.npz"

    def has_trace(self, cell: Cell) -> bool:
        """The first seed's cells keep their traces, for the plots."""
        return cell.seed == self.first_seed

    def remove_temporary(self) -> None:
        """Delete temporary files left by killed runs (call only while holding the folder's lock)."""
        for tmp in self.directory.glob(".*.tmp"):
            tmp.unlink(missing_ok=True)

    def write(self, cell: Cell, row: dict, trace: dict[str, np.ndarray] | None) -> None:
        """Store ``row`` (and the ``trace`` arrays of the first seed); the JSON file comes last."""
        trace_sha = None
        if trace is not None and self.has_trace(cell):
            buffer = io.BytesIO()
            np.savez_compressed(buffer, **{k: np.asarray(trace[k]) for k in TRACE_ARRAYS})
            data = buffer.getvalue()
            atomic_write_bytes(self.trace_path(cell), data)
            trace_sha = hashlib.sha256(data).hexdigest()
        body = {"row": row, "trace_sha256": trace_sha}
        record = {"schema": CELL_SCHEMA, **body, "sha256": hashlib.sha256(_canonical(body)).hexdigest()}
        atomic_write_bytes(self.json_path(cell), json.dumps(record, default=json_default).encode())

    def read(self, cell: Cell) -> dict | None:
        """The stored row of ``cell``; ``None`` when missing or, with a warning naming the file, corrupt."""
        path = self.json_path(cell)
        if not path.exists():
            return None
        try:
            row, trace_sha = self._checked_json(cell, path)
        except _Corrupt as exc:
            return self._corrupt(path, exc)
        if self.has_trace(cell):
            trace = self.trace_path(cell)
            try:
                self._check_trace(trace, trace_sha, row)
            except _Corrupt as exc:
                return self._corrupt(trace, exc)
        return row

    @staticmethod
    def _corrupt(path: Path, exc: Exception) -> None:
        warnings.warn(f"{path}: corrupt leaderboard cell ({exc}); computing it again", CorruptCellWarning,
                      stacklevel=3)
        return None

    @staticmethod
    def _checked_json(cell: Cell, path: Path) -> tuple[dict, str | None]:
        try:
            record = json.loads(path.read_bytes())
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise _Corrupt(f"not readable JSON: {exc}") from None
        if not isinstance(record, dict) or record.get("schema") != CELL_SCHEMA:
            raise _Corrupt(f"not a {CELL_SCHEMA} record")
        row, trace_sha = record.get("row"), record.get("trace_sha256")
        if not isinstance(row, dict) or not (trace_sha is None or isinstance(trace_sha, str)):
            raise _Corrupt("its row or trace checksum has the wrong type")
        if record.get("sha256") != hashlib.sha256(_canonical({"row": row, "trace_sha256": trace_sha})).hexdigest():
            raise _Corrupt("its checksum does not match its content")
        for name, value in cell.as_dict().items():
            if row.get(name) != value:
                raise _Corrupt(f"{name} is {row.get(name)!r}, expected {value!r}")
        for name, value in row.items():
            if name in METRICS and not (value is None or (isinstance(value, (int, float))
                                                          and not isinstance(value, bool))):
                raise _Corrupt(f"metric {name} is {value!r}, not a number")
        return row, trace_sha

    @staticmethod
    def _check_trace(path: Path, trace_sha: str | None, row: dict) -> None:
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise _Corrupt(f"its trace cannot be read: {exc.strerror or exc}") from None
        if trace_sha is None or hashlib.sha256(data).hexdigest() != trace_sha:
            raise _Corrupt("its checksum does not match the one stored in the cell")
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as npz:
                arrays = {k: npz[k] for k in TRACE_ARRAYS}
        except Exception as exc:  # BadZipFile, KeyError, ValueError, ...: any unreadable archive
            raise _Corrupt(f"not a readable trace archive: {type(exc).__name__}: {exc}") from None
        n = row.get("episode_length")
        n = n + 1 if isinstance(n, int) else arrays["t"].shape[0]
        shapes = {"t": (n,), "error": (n, 2), "torque": (n, 2)}
        for k, shape in shapes.items():
            a = arrays[k]
            if a.shape != shape or a.dtype.kind != "f":
                raise _Corrupt(f"trace {k} has shape {a.shape} and dtype {a.dtype}, expected {shape} floats")
