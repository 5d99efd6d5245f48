"""Where the package's own data lives: the shipped configs and trained models.

Both ship inside the package (``fsmc_gym/configs``, ``fsmc_gym/models``; the top-level ``configs``
and ``models`` of a checkout are links to them) and are found through :mod:`importlib.resources`,
so a named scenario, an agent's gains, the leaderboard suite and the shipped PPO models load from an
installed wheel run from any folder.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

__all__ = ["AGENT_CONFIG_DIR", "CONFIG_DIR", "LEADERBOARD_CONFIG", "MODELS_DIR", "SCENARIO_DIR", "model_dir"]

_ROOT = Path(str(files("fsmc_gym")))
CONFIG_DIR = _ROOT / "configs"
"""The shipped configs: ``scenarios/``, ``agents/`` (gains, PPO hyper-parameters), ``leaderboard.yaml``."""
SCENARIO_DIR = CONFIG_DIR / "scenarios"
AGENT_CONFIG_DIR = CONFIG_DIR / "agents"
LEADERBOARD_CONFIG = CONFIG_DIR / "leaderboard.yaml"
MODELS_DIR = _ROOT / "models"
"""The shipped trained agents, one folder per agent (``ppo``, ``ppo_residual``)."""


def model_dir(agent_name: str, root: str | Path | None = None) -> Path:
    """The model folder of the learned agent ``agent_name`` under ``root`` (default the shipped
    models; ``ppo-residual`` -> ``models/ppo_residual``): the one place the name-to-folder rule is written."""
    return (MODELS_DIR if root is None else Path(root)) / agent_name.replace("-", "_")
