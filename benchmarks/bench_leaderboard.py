"""Wall time of the leaderboard (issue 10 item 6): the quick board and the full board, each into a
fresh cells folder with ``--workers 2``, the median of ``--runs`` runs. Prints a markdown table.

    .venv/bin/python benchmarks/bench_leaderboard.py [--runs N] [--only quick|full] [--keep DIR]

Targets on the 2-core machine: full under 180 s, quick under 40 s (benchmarks/README.md). Not a test:
the machine may be shared, so beside the wall time the table gives the CPU time of the board and all
its workers (user + system, from ``getrusage(RUSAGE_CHILDREN)``) and CPU / 2, the wall time the run
would take on the two cores alone (a lower bound: it leaves out the workers' idle waits).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BOARDS = {"quick": ["--quick"], "full": []}
TARGET_S = {"quick": 40.0, "full": 180.0}


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def wall_time(flags: list[str], keep: Path | None = None) -> tuple[float, float]:
    """``(wall, cpu)`` seconds of one board into a fresh folder (``keep``, which must not exist, or a
    temporary one)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = keep if keep is not None else Path(tmp) / "board"
        if out.exists():
            raise SystemExit(f"--keep: {out} exists; the board must start from a fresh cells folder")
        start, cpu = time.perf_counter(), _children_cpu()
        subprocess.run([sys.executable, "-m", "fsmc_gym.experiments.cli", "leaderboard", *flags, "--workers", "2",
                        "--no-progress", "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - start, _children_cpu() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--only", choices=sorted(BOARDS))
    parser.add_argument("--keep", type=Path, help="keep the last run's boards in KEEP/<board> (fresh folders)")
    args = parser.parse_args()
    print("| board | runs | median wall time [s] | median CPU time [s] | CPU / 2 [s] | target [s] |\n"
          "|---|---|---|---|---|---|")
    for name, flags in BOARDS.items():
        if args.only and name != args.only:
            continue
        times = [wall_time(flags, args.keep / name if args.keep and i == args.runs - 1 else None)
                 for i in range(args.runs)]
        wall, cpu = (statistics.median(t[i] for t in times) for i in (0, 1))
        print(f"| {name} (--workers 2, fresh cells) | {args.runs} | {wall:.1f} | {cpu:.1f} | {cpu / 2:.1f} | "
              f"{TARGET_S[name]:.0f} |", flush=True)


if __name__ == "__main__":
    main()
