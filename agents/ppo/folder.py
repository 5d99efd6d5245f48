"""A PPO model folder: what it holds, how it is read without unpickling, and how it is written.

::

    <folder>/
      model.zip          the stable-baselines3 PPO model (policy weights; read with weights_only)
      vecnormalize.npz   the normalization statistics as plain arrays (agents.ppo.normalization)
      agent.json         observation scaling, residual fraction, torque limit, timesteps, ...

``agent.json`` ``"normalization"`` says which statistics the model needs: ``{"file":
"vecnormalize.npz"}`` (the file must be there) or ``null`` (the model was trained without
VecNormalize). Every file is validated on load, and a missing, truncated or malformed one raises
:class:`ModelFolderError` naming it.

Nothing in a folder is unpickled. SB3's ``model.zip`` stores a few objects (the policy class, the
spaces, the schedules, the last rollout observation) as cloudpickle inside its ``data`` JSON;
:func:`load_model` gives ``PPO.load`` every one of them as a known value through ``custom_objects``
(the spaces from ``agent.json``, SB3's ``ActorCriticPolicy`` after checking the stored class name),
so no pickle in the zip is ever deserialized, and refuses a zip that stores any other object.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.policies import ActorCriticPolicy

from agents.ppo.normalization import NORMALIZATION_FILE, ModelFolderError, ObservationNormalization, \
    read_statistics, write_statistics
from fsmc_gym.files import json_default

__all__ = ["META_FILE", "MODEL_FILE", "NORMALIZATION_FILE", "ModelFolderError", "load_model", "read_meta",
           "read_normalization", "resolve", "save_agent"]

MODEL_FILE = "model.zip"
META_FILE = "agent.json"
ACTION_SPACE = spaces.Box(-1.0, 1.0, (2,), np.float32)
"""The env's action space (normalized joint torques), what every PPO model acts in."""
_INFERENCE_ONLY: dict[str, Any] = {
    "learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0, "clip_range_vf": None,
    "_last_obs": None, "_last_episode_starts": None, "_last_original_obs": None, "ep_info_buffer": None,
    "ep_success_buffer": None, "rollout_buffer_class": None}
"""What an agent that only predicts gives ``PPO.load`` instead of the zip's pickled objects."""


def resolve(path: str | Path) -> tuple[Path, Path]:
    """``(model zip, folder)`` of a model folder or of a ``model.zip`` inside one."""
    p = Path(path)
    if p.is_dir():
        model = p / MODEL_FILE
    elif p.suffix == ".zip":
        model, p = p, p.parent
    elif p.with_suffix(".zip").is_file():
        model, p = p.with_suffix(".zip"), p.parent
    else:
        raise FileNotFoundError(f"no PPO model at {path!s}: expected a folder with {MODEL_FILE} or a .zip file")
    if not model.is_file():
        raise FileNotFoundError(f"no PPO model file {model}")
    return model, p


def read_meta(folder: Path) -> dict:
    """The folder's ``agent.json`` (a JSON object), or :class:`ModelFolderError` naming it."""
    path = folder / META_FILE
    try:
        meta = json.loads(path.read_text())
    except FileNotFoundError:
        raise ModelFolderError(f"{path}: missing (every model folder has one: its scaling and normalization)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFolderError(f"{path}: not valid JSON: {exc}") from None
    if not isinstance(meta, dict):
        raise ModelFolderError(f"{path}: must hold a JSON object, got {type(meta).__name__}")
    return meta


def read_normalization(folder: Path, meta: dict, size: int) -> ObservationNormalization | None:
    """The observation normalization ``agent.json`` asks for (``None``: none).

    ``"normalization": null`` means none; ``{"file": name}`` names the ``.npz`` in the folder; a
    folder without the key (written before the key existed) needs ``vecnormalize.npz``."""
    entry = meta.get("normalization", {"file": NORMALIZATION_FILE})
    if entry is None:
        return None
    name = entry.get("file") if isinstance(entry, dict) else None
    if not isinstance(name, str) or Path(name).name != name or not name.endswith(".npz"):
        raise ModelFolderError(f"{folder / META_FILE}: normalization must be null or {{\"file\": \"<name>.npz\"}} "
                               f"(a file in the folder), got {entry!r}")
    return read_statistics(folder / name, size)


def _stored_objects(model_file: Path) -> dict:
    """The ``data`` JSON of an SB3 zip, read as text (nothing deserialized)."""
    try:
        with zipfile.ZipFile(model_file) as archive:
            names = set(archive.namelist())
            missing = {"data", "policy.pth"} - names
            if missing:
                raise ModelFolderError(f"{model_file}: not a stable-baselines3 model: no {sorted(missing)} in the zip")
            data = json.loads(archive.read("data"))
    except ModelFolderError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelFolderError(f"{model_file}: not a readable stable-baselines3 model zip: {exc}") from None
    if not isinstance(data, dict):
        raise ModelFolderError(f"{model_file}: the zip's data is not a JSON object")
    return data


def load_model(model_file: Path, observation_space: spaces.Box, device: str = "cpu") -> PPO:
    """``PPO.load`` of ``model_file`` with every pickled object replaced by a known value."""
    data = _stored_objects(model_file)
    pickled = {key for key, value in data.items() if isinstance(value, dict) and ":serialized:" in value}
    policy = data.get("policy_class", {})
    if not (isinstance(policy, dict) and policy.get("__module__") == "stable_baselines3.common.policies"
            and "ActorCriticPolicy." in str(policy.get("__init__", ""))):
        raise ModelFolderError(f"{model_file}: the policy is not stable-baselines3's ActorCriticPolicy (MlpPolicy)")
    stored_shape = (data.get("observation_space") or {}).get("_shape")
    if stored_shape is not None and tuple(stored_shape) != observation_space.shape:
        raise ModelFolderError(f"{model_file}: the policy takes observations of shape {tuple(stored_shape)}, "
                               f"agent.json's observation scaling gives {observation_space.shape}")
    custom = {**_INFERENCE_ONLY, "policy_class": ActorCriticPolicy, "observation_space": observation_space,
              "action_space": ACTION_SPACE}
    unknown = sorted(pickled - set(custom))
    if unknown:
        raise ModelFolderError(f"{model_file}: stores pickled object(s) {unknown} that an agent does not unpickle")
    try:
        return PPO.load(model_file, device=device, custom_objects=custom)
    except (RuntimeError, ValueError, KeyError, EOFError, AssertionError, zipfile.BadZipFile, OSError) as exc:
        raise ModelFolderError(f"{model_file}: cannot load the PPO model: {type(exc).__name__}: {exc}") from None


def save_agent(folder: Path, model: PPO, vecnormalize, meta: dict) -> Path:
    """Write the folder an agent loads (``model.zip``, ``vecnormalize.npz`` when the model was
    trained with VecNormalize, ``agent.json`` last, so a folder with it is complete)."""
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / MODEL_FILE)
    meta = dict(meta)
    if vecnormalize is not None:
        write_statistics(folder / NORMALIZATION_FILE, vecnormalize)
        meta["normalization"] = {"file": NORMALIZATION_FILE}
    else:
        meta["normalization"] = None
    tmp = folder / (META_FILE + ".tmp")
    tmp.write_text(json.dumps(meta, indent=2, default=json_default) + "\n")
    os.replace(tmp, folder / META_FILE)
    return folder
