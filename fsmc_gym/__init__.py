"""fsmc-gym: robust task-space control of an uncertain two-link arm, as a Gymnasium environment.

Importing the package registers ``TaskSpaceTwoLink-v0`` (Gymnasium 1.x loads no plugin entry
points), so ``gym.make("TaskSpaceTwoLink-v0")`` works after ``import fsmc_gym`` and
``gym.make("fsmc_gym:TaskSpaceTwoLink-v0")`` works without it.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from fsmc_gym.model import ArmParams
from fsmc_gym.observation import OBS_FIELDS, OBS_SIZE, OBS_SLICES, unpack
from fsmc_gym.scenario import Scenario, ScenarioError, load_scenario

__version__ = "0.1.0"
ENV_ID = "TaskSpaceTwoLink-v0"

if ENV_ID not in registry:
    register(id=ENV_ID, entry_point="fsmc_gym.env:TaskSpaceTwoLinkEnv",
             vector_entry_point="fsmc_gym.vector_env:TaskSpaceTwoLinkVectorEnv")

__all__ = ["ArmParams", "ENV_ID", "OBS_FIELDS", "OBS_SIZE", "OBS_SLICES", "Scenario", "ScenarioError",
           "load_scenario", "unpack", "__version__"]
