"""The ``fsmc-gym`` command line: ``evaluate``, ``reproduce``, ``train``, ``leaderboard``, ``render``.

The command line sits in the experiments layer, above the agents and the environment core. Only
``train`` defers its import (stable-baselines3 and torch take seconds), so ``--help`` stays quick.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import gymnasium as gym

import agents
from fsmc_gym.experiments.animation import render_episode
from fsmc_gym.experiments.leaderboard import DEFAULT_CONFIG, run_leaderboard
from fsmc_gym.experiments.reproduction import reproduce
from fsmc_gym.metrics import run_episode


def _metrics_table(rows: list[dict], columns: list[str]) -> str:
    head = "| " + " | ".join(columns) + " |"
    rule = "|" + "|".join("---" for _ in columns) + "|"
    body = []
    for row in rows:
        cells = []
        for c in columns:
            v = row.get(c, "")
            cells.append(f"{v:.4g}" if isinstance(v, float) else str(v))
        body.append("| " + " | ".join(cells) + " |")
    return "\n".join([head, rule, *body])


EVAL_COLUMNS = ["agent", "scenario", "seed", "max_abs_error_x", "max_abs_error_y", "rmse", "torque_tv_rate_1",
                "torque_tv_rate_2", "hf_power_share_1", "hf_power_share_2", "saturated_share", "episode_return",
                "episode_length", "termination_reason", "predict_us"]


def cmd_evaluate(args: argparse.Namespace) -> int:
    overrides = {"horizon": args.horizon} if args.horizon else {}
    env = gym.make("TaskSpaceTwoLink-v0", scenario=args.scenario, backend=args.backend, **overrides)
    agent_kwargs = {"path": args.path} if args.path else {}
    policy = agents.make(args.agent, env, **agent_kwargs)
    rows = []
    for seed in range(args.seed, args.seed + args.episodes):
        rec = run_episode(policy, env, seed=seed)
        rows.append({"agent": args.agent, "scenario": env.unwrapped.scenario.name, "seed": seed, **rec.metrics})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        print(_metrics_table(rows, EVAL_COLUMNS))
    return 0


def cmd_reproduce(args: argparse.Namespace) -> int:
    reproduce(Path(args.out), horizon=args.horizon)
    return 0


def cmd_train(args: argparse.Namespace) -> int:
    # Deferred on purpose: training imports stable-baselines3 and torch (seconds).
    from fsmc_gym.experiments.training import train_from_config

    train_from_config(args.algo, Path(args.config), out=Path(args.out) if args.out else None,
                      timesteps=args.timesteps, seed=args.seed, progress_bar=not args.no_progress)
    return 0


def cmd_leaderboard(args: argparse.Namespace) -> int:
    run_leaderboard(Path(args.config) if args.config else DEFAULT_CONFIG, Path(args.out), quick=args.quick, workers=args.workers,
                    progress=not args.no_progress)
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    render_episode(args.agent, Path(args.out), scenario=args.scenario, backend=args.backend,
                   horizon=args.horizon, seed=args.seed, path=args.path)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fsmc-gym", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("evaluate", help="run an agent on a scenario and print its episode metrics")
    p.add_argument("agent", help="a registered agent: ctc, smc, bl-smc, fsmc, ppo, ppo-residual, ...")
    p.add_argument("--scenario", default="paper", help="a YAML file or a name in configs/scenarios (default paper)")
    p.add_argument("--backend", default="analytic", choices=["analytic", "pymunk"])
    p.add_argument("--episodes", type=_positive_int, default=1)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--horizon", type=_positive_float, default=None, help="override the scenario's horizon [s]")
    p.add_argument("--path", default=None, help="model file for learned agents")
    p.add_argument("--json", action="store_true", help="print JSON instead of a markdown table")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("reproduce", help="the paper's three simulation steps: figures and a metrics table")
    p.add_argument("--out", default="out/reproduction", help="output folder (default out/reproduction)")
    p.add_argument("--horizon", type=_positive_float, default=10.0, help="episode length [s] (default 10)")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("train", help="train a learned agent from an rl-zoo3-style YAML config")
    p.add_argument("algo", choices=["ppo", "ppo-residual"])
    p.add_argument("--config", required=True, help="hyper-parameter YAML, e.g. configs/agents/ppo.yaml")
    p.add_argument("--out", default=None, help="output folder (default models/<algo>)")
    p.add_argument("--timesteps", type=_positive_int, default=None, help="override n_timesteps")
    p.add_argument("--seed", type=int, default=None, help="override the config's seed")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("leaderboard", help="evaluate every agent over the scenario suite")
    p.add_argument("--config", default=None, help="the suite (default: the shipped configs/leaderboard.yaml)")
    p.add_argument("--out", default="out/leaderboard")
    p.add_argument("--quick", action="store_true", help="short horizons and fewer seeds")
    p.add_argument("--workers", type=_positive_int, default=1, help="parallel worker processes")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_leaderboard)

    p = sub.add_parser("render", help="an animation (GIF) of one episode of an agent")
    p.add_argument("agent")
    p.add_argument("--out", required=True, help="output file, .gif")
    p.add_argument("--scenario", default="paper")
    p.add_argument("--backend", default="analytic", choices=["analytic", "pymunk"])
    p.add_argument("--horizon", type=_positive_float, default=2.0)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--path", default=None, help="model file for learned agents")
    p.set_defaults(func=cmd_render)
    return parser


def _positive(kind: type):
    """An argparse type: ``kind`` (int or float) parsed from the text, and positive."""

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {'an integer' if kind is int else 'a number'}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"{text!r} must be {'at least 1' if kind is int else 'positive'}")
        return value

    return parse


_positive_int, _positive_float = _positive(int), _positive(float)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, KeyError) as exc:
        print(f"fsmc-gym {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
