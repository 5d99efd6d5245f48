"""One leaderboard run: lock the output folder, compute the missing cells, write the board.

``run_leaderboard(config, out)`` evaluates each (agent, scenario, seed) cell not yet stored in
``out/cells/`` (:mod:`.cells`), in ``workers`` processes (:mod:`.jobs`), then aggregates every cell
(:mod:`.ranking`) into ``leaderboard.md``, ``.csv``, ``.json`` (:mod:`.report`), the plots
(:mod:`.plots`, with matplotlib) and ``leaderboard.html`` (:mod:`.webpage`; its plots with plotly): without
the ``plots`` extra, one line per output left out says which extra draws it. The learned agents'
training-seed section (:mod:`.seeds`) is the full board's; ``--quick`` leaves it out.

* **Resuming.** Finished cells are stored as they come; a run killed at any point is resumed by the
  same command, which recomputes only the missing and the corrupt cells (a warning names each
  corrupt file).
* **Stopping.** SIGINT (Ctrl-C) and SIGTERM stop the run at once: queued jobs are cancelled, running
  workers terminated, finished cells kept, and :class:`LeaderboardInterrupted` says how many.
* **One run per folder.** A run holds ``out/.lock`` (:mod:`filelock`) from start to end. A second run
  into the same folder does not wait: it fails at once with :class:`LeaderboardBusy`, naming the lock
  file and the pid of the run holding it (written beside it, in ``out/.lock.pid``).
"""

from __future__ import annotations

import os
import signal
from contextlib import closing
from pathlib import Path
from typing import Mapping, Sequence

from filelock import FileLock, Timeout

from fsmc_gym.experiments.leaderboard.cells import CellStore, cells_of
from fsmc_gym.experiments.leaderboard.config import LeaderboardError, load_config
from fsmc_gym.experiments.leaderboard.jobs import interrupts_as_keyboard, jobs_of, run_jobs
from fsmc_gym.experiments.leaderboard.ranking import aggregate
from fsmc_gym.experiments.leaderboard.report import write_outputs
from fsmc_gym.experiments.leaderboard.seeds import seeds_summary
from fsmc_gym.experiments.leaderboard.webpage import write_page
from fsmc_gym.experiments.executors import LocalExecutor
from fsmc_gym.experiments.extras import missing, skipped

__all__ = ["LeaderboardBusy", "LeaderboardInterrupted", "run_leaderboard"]


class LeaderboardBusy(LeaderboardError):
    """Another run holds the output folder's lock."""


class LeaderboardInterrupted(KeyboardInterrupt):
    """The run was stopped by a signal; its finished cells are kept. ``signum`` is the signal
    (``SIGINT`` for a plain :class:`KeyboardInterrupt`); the exit status it calls for is
    ``128 + signum`` (130, 143)."""

    def __init__(self, signum: int, finished: int, total: int, cells_dir: Path) -> None:
        self.signum, self.finished, self.total, self.cells_dir = signum, finished, total, cells_dir
        super().__init__(f"interrupted by {signal.Signals(signum).name}: {finished} of {total} cells are finished "
                         f"and kept in {cells_dir}; run the same command again to resume")

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def _output_folder(out: Path) -> Path:
    """``out`` created if needed; a :class:`LeaderboardError` naming it when it is a file or unwritable."""
    try:
        (out / "cells").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise LeaderboardError(f"--out {str(out)!r}: cannot create the output folder: {exc.strerror or exc}") from None
    if not os.access(out / "cells", os.W_OK | os.X_OK):
        raise LeaderboardError(f"--out {str(out)!r}: the output folder is not writable")
    return out


def _lock(out: Path) -> FileLock:
    """The held lock of ``out`` (module docstring); :class:`LeaderboardBusy` when another run has it."""
    path = out / ".lock"
    lock = FileLock(path)
    try:
        lock.acquire(timeout=0)
    except Timeout:
        try:
            holder = f"pid {int((out / '.lock.pid').read_text())}"
        except (OSError, ValueError):
            holder = "pid unknown"
        raise LeaderboardBusy(f"another leaderboard run holds {path} ({holder}); wait for it to end, "
                              "or write to another --out") from None
    except OSError as exc:
        raise LeaderboardError(f"--out {str(out)!r}: cannot lock {path}: {exc.strerror or exc}") from None
    (out / ".lock.pid").write_text(str(os.getpid()))
    return lock


def run_leaderboard(config: str | Path, out: str | Path, quick: bool = False, workers: int = 1,
                    progress: bool = True, split: str = "test", executor=None, agents: Sequence[str] = (),
                    agent_gains: Mapping[str, str | Path] | None = None) -> dict:
    """Evaluate every cell not yet in ``out/cells`` and write the leaderboard (on ``executor``, an
    :class:`~fsmc_gym.experiments.executors.Executor`, when given; else ``workers`` local processes); returns a summary
    ``{"computed": n, "reused": m, "rows": [...], "table": [...], "notes": [...]}`` (``notes``: one line per
    output left out, e.g. the figures without the plots extra). ``agents`` join the config's agents (import
    specs ``mypkg.mymodule:MyAgent`` too), ``agent_gains`` maps an agent to its gains YAML
    (:func:`.config.load_config`)."""
    cfg = load_config(config, quick=quick, split=split, extra_agents=agents, agent_gains=agent_gains)
    out = _output_folder(Path(out))
    lock = _lock(out)
    try:
        store = CellStore(out / "cells", cfg.seeds[0])
        store.remove_temporary()
        cells = cells_of(cfg)
        done = {c.key: row for c in cells if c.reusable and (row := store.read(c)) is not None}
        todo = [c for c in cells if c.key not in done]
        bar = _progress(len(cells), len(done), progress)
        computed = 0
        with interrupts_as_keyboard() as caught:
            # closing(): the workers are stopped here, wherever the interrupt lands, not when the
            # generator is collected
            try:
                with closing(run_jobs(jobs_of(todo), cfg, str(store.directory), workers, executor)) as finished_jobs:
                    for job_rows in finished_jobs:
                        for row in job_rows:
                            done[row["key"]] = row
                            computed += 1
                            bar.update(1)
            except KeyboardInterrupt:
                bar.close()
                # counted on disk: a worker may have stored cells it had not yet reported
                kept = sum(store.json_path(c).is_file() for c in cells)
                raise LeaderboardInterrupted(caught["signal"] or signal.SIGINT, kept, len(cells),
                                             store.directory) from None
        bar.close()
        rows = [done[c.key] for c in cells]
        table = aggregate(rows, cfg)
        # the training-seed section is the full board's: a quick run is a smoke test of the pipeline
        seeds = [] if cfg.quick else seeds_summary(cfg, out, executor or (LocalExecutor(workers) if workers > 1 else None))
        stamp = write_outputs(out, cfg, rows, table, seeds)
        notes = _plots(out, cfg, rows, table)
        notes += write_page(out, cfg, rows, table, seeds, stamp)
    finally:
        (out / ".lock.pid").unlink(missing_ok=True)
        lock.release()
    return {"computed": computed, "reused": len(cells) - computed, "rows": rows, "table": table, "seeds": seeds,
            "notes": notes}


def _plots(out: Path, cfg, rows: list[dict], table: list[dict]) -> list[str]:
    """Draw the PNG figures (:mod:`.plots`); without matplotlib, the one line that says which extra draws them."""
    if missing("matplotlib"):
        return [skipped("the figures (pareto_*.png, traces_*.png, error_vs_chattering.png)", "matplotlib")]
    # Deferred on purpose: the plots import matplotlib (the optional plots extra).
    from fsmc_gym.experiments.leaderboard.plots import plot_leaderboard

    plot_leaderboard(out, cfg, rows, table)
    return []


def _progress(total: int, initial: int, enabled: bool):
    try:
        # Deferred on purpose: tqdm comes with the rl extra.
        from tqdm.auto import tqdm

        return tqdm(total=total, initial=initial, desc="leaderboard cells", unit="cell", disable=not enabled)
    except ImportError:  # pragma: no cover
        return _NoProgress()


class _NoProgress:
    def update(self, n: int) -> None: ...

    def close(self) -> None: ...
