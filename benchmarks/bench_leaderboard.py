"""Wall time of the leaderboard (issue 10 item 6): the quick board and the full board, each into a
fresh cells folder with ``--workers 2``, the median of ``--runs`` runs. Prints a markdown table.

    .venv/bin/python benchmarks/bench_leaderboard.py [--runs N] [--only quick|full]

Targets on the 2-core machine: full under 180 s, quick under 40 s (benchmarks/README.md). Not a test:
the machine may be shared, so the figures are what this run measured.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BOARDS = {"quick": ["--quick"], "full": []}
TARGET_S = {"quick": 40.0, "full": 180.0}


def wall_time(flags: list[str]) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "fsmc_gym.experiments.cli", "leaderboard", *flags, "--workers", "2",
                        "--no-progress", "--out", str(Path(tmp) / "board")], check=True, stdout=subprocess.DEVNULL)
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--only", choices=sorted(BOARDS))
    args = parser.parse_args()
    print("| board | runs | median wall time [s] | target [s] |\n|---|---|---|---|")
    for name, flags in BOARDS.items():
        if args.only and name != args.only:
            continue
        times = [wall_time(flags) for _ in range(args.runs)]
        print(f"| {name} (--workers 2, fresh cells) | {args.runs} | {statistics.median(times):.1f} | {TARGET_S[name]:.0f} |",
              flush=True)


if __name__ == "__main__":
    main()
