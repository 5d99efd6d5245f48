"""fsmc-gym: robust task-space control of an uncertain two-link arm, as a Gymnasium environment.

Importing the package registers ``TaskSpaceTwoLink-v0`` (Gymnasium 1.x loads no plugin entry
points), so ``gym.make("TaskSpaceTwoLink-v0")`` works after ``import fsmc_gym`` and
``gym.make("fsmc_gym:TaskSpaceTwoLink-v0")`` works without it.

The registered spec carries the default scenario's step limit, ``max_episode_steps = 10 000``
(10 s at 1 ms), so ``gym.make`` adds the matching ``TimeLimit`` and wrappers that read the spec
(``TimeAwareObservation``) work. A scenario with another horizon has its own limit
(``scenario.max_episode_steps``, which the env's ``spec`` reports): :func:`make_env` passes it to
``gym.make`` (as ``gym.make(ENV_ID, scenario=..., max_episode_steps=...)`` would).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium.envs.registration import register, registry

from fsmc_gym.model import ArmParams
from fsmc_gym.observation import OBS_FIELDS, OBS_SIZE, OBS_SLICES, unpack
from fsmc_gym.scenario import Scenario, ScenarioError, load_scenario

__version__ = "0.1.0"
"""The package version, written here only: pyproject.toml reads it (``[tool.setuptools.dynamic]``, a literal
setuptools reads without importing the package), ``fsmc-gym --version`` prints it, the board stamps it."""
ENV_ID = "TaskSpaceTwoLink-v0"
MAX_EPISODE_STEPS = 10_000
"""The default scenario's ``horizon / control_period`` (10 s / 1 ms), carried by the registered spec."""

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="fsmc_gym.env:TaskSpaceTwoLinkEnv",
             vector_entry_point="fsmc_gym.vector_env:TaskSpaceTwoLinkVectorEnv",
             max_episode_steps=MAX_EPISODE_STEPS)


def make_env(scenario: Scenario | str | dict | None = None, **kwargs: Any) -> gym.Env:
    """``gym.make(ENV_ID, scenario=..., **kwargs)`` with the ``TimeLimit`` of the scenario's own horizon
    (``max_episode_steps = horizon / control_period``) unless ``max_episode_steps`` is given."""
    overrides = {k: v for k, v in kwargs.items() if k not in ("backend", "render_mode", "max_episode_steps",
                                                              "disable_env_checker")}
    steps = kwargs.pop("max_episode_steps", None)
    if steps is None:
        steps = load_scenario(scenario, **overrides).max_episode_steps
    return gym.make(ENV_ID, scenario=scenario, max_episode_steps=steps, **kwargs)

__all__ = ["ArmParams", "ENV_ID", "MAX_EPISODE_STEPS", "OBS_FIELDS", "OBS_SIZE", "OBS_SLICES", "Scenario", "ScenarioError",
           "load_scenario", "make_env", "unpack", "__version__"]
