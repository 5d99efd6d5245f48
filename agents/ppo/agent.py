"""Learned agents: PPO (stable-baselines3) policies with the same ``predict`` as the classical agents.

Two agents, trained by :mod:`fsmc_gym.experiments.training` and loaded from a model folder::

    models/ppo/                      models/ppo_residual/
      model.zip                        model.zip          the SB3 PPO policy
      vecnormalize.pkl                 vecnormalize.pkl   SB3 VecNormalize statistics
      agent.json                       agent.json         observation scaling, residual fraction, ...

* :class:`PPOAgent` (``"ppo"``): an MLP policy on the observation, nothing else. Its action is the
  normalized joint torque itself (from scratch: no model, no feed-forward).
* :class:`ResidualPPOAgent` (``"ppo-residual"``): the fuzzy sliding-mode controller (``"fsmc"``)
  plus a learned correction scaled to a fraction of the torque limit,
  ``a = clip(a_fsmc + fraction * a_ppo, -1, 1)`` (:func:`residual_action`), exactly what the
  batched env of :mod:`fsmc_gym.experiments.training` applies during training.

Observation pre-processing (:class:`ObservationScaler`). The raw observation is in physical units
(errors of millimetres next to torques of hundreds of N m), so before SB3's optional
``VecNormalize`` each named slice is divided by a fixed physical scale and may be passed through a
symmetric log ``sign(z) log(1 + |z|)`` (fine resolution near zero, bounded range for large
errors); slices can be dropped (by default the time ``t``: the reference is periodic, and a policy
trained on short horizons would otherwise see times it never saw during training). The scaler is
part of the saved agent (``agent.json``) and applied identically at training and predict time.

Deterministic actions for one observation are computed by a numpy copy of the policy's mean
network (tens of microseconds); batches and stochastic actions go through SB3's ``predict``. Both
paths are tested equal.
"""

from __future__ import annotations

import json
import math
import pickle
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from agents.registry import make
from fsmc_gym.resources import model_dir
from fsmc_gym.observation import OBS_FIELDS, OBS_SIZE, OBS_SLICES

__all__ = ["DEFAULT_OBSERVATION_SCALING", "ObservationScaler", "PPOAgent", "ResidualPPOAgent", "load_agent",
           "residual_action"]

MODEL_FILE = "model.zip"
INFERENCE_ONLY = {"learning_rate": 0.0, "lr_schedule": lambda _: 0.0, "clip_range": lambda _: 0.0}
"""``custom_objects`` of ``PPO.load`` for a model that only predicts."""
VECNORM_FILE = "vecnormalize.pkl"
META_FILE = "agent.json"

#: Default physical scales [unit of the slice] and transforms; ``drop`` removes the slice.
DEFAULT_OBSERVATION_SCALING: dict[str, dict[str, Any]] = {
    "q": {"scale": 1.0},          # rad
    "dq": {"scale": 1.0},         # rad/s
    "x": {"scale": 1.0},          # m
    "dx": {"scale": 0.2},         # m/s (reference speed 0.2 m/s)
    "e": {"scale": 1e-3},         # m -> mm
    "de": {"scale": 1e-2},        # m/s -> cm/s
    "x_ref": {"scale": 1.0},      # m
    "dx_ref": {"scale": 0.2},     # m/s
    "ddx_ref": {"scale": 0.2},    # m/s^2
    "torque": {"scale": 500.0},   # N m
    "t": {"drop": True},          # s
}
_SCALING_KEYS = {"scale", "offset", "symlog", "drop"}


class ObservationScaler:
    """Fixed, physically motivated pre-processing of the 21-float observation, per named slice.

    ``spec`` maps slice names (:data:`fsmc_gym.OBS_SLICES`) to ``{"scale": s, "offset": o,
    "symlog": bool, "drop": bool}``; entries not given keep :data:`DEFAULT_OBSERVATION_SCALING`.
    ``z = (obs - offset) / scale``, then ``sign(z) log1p(|z|)`` where ``symlog``; dropped slices are
    removed. ``clip`` bounds the result (``None``: no clipping).
    """

    def __init__(self, spec: dict | None = None, clip: float | None = 100.0, where: str = "observation_scaling"):
        merged = {k: dict(v) for k, v in DEFAULT_OBSERVATION_SCALING.items()}
        for name, entry in (spec or {}).items():
            if name not in OBS_SLICES:
                raise ValueError(f"{where}: unknown observation slice {name!r}; known: {list(OBS_SLICES)}")
            if not isinstance(entry, dict):
                raise ValueError(f"{where}.{name} must be a mapping with keys {sorted(_SCALING_KEYS)}, got {entry!r}")
            unknown = sorted(set(entry) - _SCALING_KEYS)
            if unknown:
                raise ValueError(f"{where}.{name}: unknown key(s) {unknown}; known: {sorted(_SCALING_KEYS)}")
            merged[name] = {**merged[name], **entry}
        for name, entry in merged.items():
            scale = entry.get("scale", 1.0)
            if not isinstance(scale, (int, float)) or isinstance(scale, bool) or not math.isfinite(scale) or scale <= 0:
                raise ValueError(f"{where}.{name}.scale must be a positive number, got {scale!r}")
            offset = entry.get("offset", 0.0)
            offsets = np.broadcast_to(np.asarray(offset, dtype=float), (OBS_SLICES[name].stop - OBS_SLICES[name].start,))
            if not np.all(np.isfinite(offsets)):
                raise ValueError(f"{where}.{name}.offset must be finite, got {offset!r}")
            for flag in ("symlog", "drop"):
                if not isinstance(entry.get(flag, False), bool):
                    raise ValueError(f"{where}.{name}.{flag} must be true or false, got {entry[flag]!r}")
        if clip is not None and (not isinstance(clip, (int, float)) or not clip > 0):
            raise ValueError(f"{where}: clip must be a positive number or null, got {clip!r}")
        self.spec = merged
        self.clip = None if clip is None else float(clip)
        keep, scale, offset, symlog = [], [], [], []
        for name, size in OBS_FIELDS:
            entry = merged[name]
            if entry.get("drop", False):
                continue
            sl = OBS_SLICES[name]
            keep.extend(range(sl.start, sl.stop))
            scale.extend([float(entry.get("scale", 1.0))] * size)
            offset.extend(np.broadcast_to(np.asarray(entry.get("offset", 0.0), dtype=float), (size,)).tolist())
            symlog.extend([bool(entry.get("symlog", False))] * size)
        if not keep:
            raise ValueError(f"{where}: every observation slice is dropped")
        self.index = np.asarray(keep, dtype=int)
        self.inv_scale = 1.0 / np.asarray(scale)
        self.offset = np.asarray(offset)
        self.symlog = np.asarray(symlog, dtype=bool)
        self.any_symlog = bool(self.symlog.any())
        self.size = int(self.index.size)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        z = (np.asarray(obs, dtype=np.float64)[..., self.index] - self.offset) * self.inv_scale
        if self.any_symlog:
            z = np.where(self.symlog, np.sign(z) * np.log1p(np.abs(z)), z)
        if self.clip is not None:
            z = np.clip(z, -self.clip, self.clip)
        return z

    def observation_space(self) -> spaces.Box:
        bound = np.inf if self.clip is None else self.clip
        return spaces.Box(-bound, bound, (self.size,), np.float64)

    def to_dict(self) -> dict:
        return {"spec": self.spec, "clip": self.clip}

    @classmethod
    def from_dict(cls, data: dict) -> "ObservationScaler":
        return cls(data.get("spec"), clip=data.get("clip", 100.0))


def residual_action(base_action: np.ndarray, correction: np.ndarray, fraction: float) -> np.ndarray:
    """``clip(base + fraction * clip(correction, -1, 1), -1, 1)``: the residual agent's action."""
    corr = np.clip(np.asarray(correction, dtype=np.float64), -1.0, 1.0)
    return np.clip(np.asarray(base_action, dtype=np.float64) + fraction * corr, -1.0, 1.0).astype(np.float32)


def _check_fraction(fraction: Any, where: str = "residual.fraction") -> float:
    if not isinstance(fraction, (int, float)) or isinstance(fraction, bool) or not 0 < fraction <= 1:
        raise ValueError(f"{where} must be a number in (0, 1], got {fraction!r}")
    return float(fraction)


def make_base_controller(env: gym.Env, name: str = "fsmc", **kwargs):
    """The classical controller under the residual, built by the agents registry."""
    return make(name, env, **kwargs)


# ------------------------------------------------------------------------------------------ agents
def _resolve(path: str | Path) -> tuple[Path, Path]:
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


def _numpy_mlp(policy) -> list | None:
    """The deterministic action network as ``[(W, b, activation), ...]`` in numpy, or ``None``."""
    import torch.nn as nn

    from stable_baselines3.common.torch_layers import FlattenExtractor

    if not isinstance(policy.pi_features_extractor, FlattenExtractor) or getattr(policy, "squash_output", False):
        return None
    acts = {nn.Tanh: np.tanh, nn.ReLU: lambda z: np.maximum(z, 0.0), nn.Identity: lambda z: z}
    layers: list = []
    for module in policy.mlp_extractor.policy_net:
        if isinstance(module, nn.Linear):
            layers.append([module.weight.detach().cpu().numpy().astype(np.float64),
                           module.bias.detach().cpu().numpy().astype(np.float64), None])
        elif type(module) in acts and layers:
            layers[-1][2] = acts[type(module)]
        else:
            return None
    net = policy.action_net
    if not isinstance(net, nn.Linear):
        return None
    layers.append([net.weight.detach().cpu().numpy().astype(np.float64),
                   net.bias.detach().cpu().numpy().astype(np.float64), None])
    return [tuple(layer) for layer in layers]


class PPOAgent:
    """A trained PPO policy (an MLP on the scaled observation) behind the agents' ``predict``.

    ``PPOAgent(env, path="models/ppo")`` loads ``model.zip``, ``vecnormalize.pkl`` and
    ``agent.json`` from the folder (``path`` may also name the zip inside it; default the shipped
    ``models/ppo``, ``models/ppo_residual`` for the residual agent). ``env`` is the env the agent
    will act in: it checks the shapes and the torque limit and keeps only the spaces (the residual
    agent builds its fsmc from it, which keeps only the nominal arm and the limits).
    ``predict(obs)`` takes one ``(21,)`` observation or a batch ``(N, 21)`` and returns
    ``(actions in [-1, 1], None)`` like stable-baselines3.
    """

    name = "ppo"
    default_path = model_dir("ppo")

    def __init__(self, env: gym.Env | None = None, path: str | Path | None = None, *, model=None,
                 vecnormalize=None, meta: dict | None = None, device: str = "cpu"):
        if model is None:
            if path is None:
                path = self.default_path
            from stable_baselines3 import PPO

            model_file, folder = _resolve(path)
            meta_file = folder / META_FILE
            meta = json.loads(meta_file.read_text()) if meta_file.is_file() else {}
            vec_file = folder / VECNORM_FILE
            if vec_file.is_file():
                with open(vec_file, "rb") as fh:
                    vecnormalize = pickle.load(fh)
            # An agent only predicts: its training schedules are not unpickled (they name the
            # training code that made them, which may since have moved).
            model = PPO.load(model_file, device=device, custom_objects=INFERENCE_ONLY)
            self.path = folder
        else:
            self.path = None
        self.meta = dict(meta or {})
        self.model = model
        self.scaler = ObservationScaler.from_dict(self.meta["observation_scaling"]) \
            if "observation_scaling" in self.meta else None
        expected = self.scaler.size if self.scaler is not None else OBS_SIZE
        if model.observation_space.shape != (expected,):
            raise ValueError(f"model at {path} expects observations of shape {model.observation_space.shape}, "
                             f"its observation scaling gives ({expected},)")
        self._obs_rms, self._clip_obs, self._eps = None, None, 1e-8
        if vecnormalize is not None and getattr(vecnormalize, "norm_obs", False):
            rms = vecnormalize.obs_rms
            self._obs_rms = (np.asarray(rms.mean, dtype=np.float64), np.sqrt(np.asarray(rms.var) + vecnormalize.epsilon))
            self._clip_obs = float(vecnormalize.clip_obs)
        # of the env only its spaces are kept (no reference to it: the agent never reaches the true arm)
        self.observation_space = self.action_space = None
        if env is not None:
            base = env.unwrapped
            if tuple(env.observation_space.shape) != (OBS_SIZE,) or tuple(env.action_space.shape) != (2,):
                raise ValueError(f"{type(self).__name__}: env has observation shape {env.observation_space.shape} "
                                 f"and action shape {env.action_space.shape}; expected ({OBS_SIZE},) and (2,)")
            trained = self.meta.get("torque_limit")
            if trained is not None and not np.allclose(trained, getattr(base, "torque_limit", trained)):
                raise ValueError(f"{type(self).__name__}: model trained with torque_limit {trained}, "
                                 f"the env has {list(base.torque_limit)}")
            self.observation_space, self.action_space = env.observation_space, env.action_space
        self._mlp = _numpy_mlp(model.policy)

    # ------------------------------------------------------------------ preprocessing
    def policy_observation(self, obs: np.ndarray) -> np.ndarray:
        """The observation as the network sees it: scaled, then normalized by VecNormalize."""
        z = np.asarray(obs, dtype=np.float64)
        if self.scaler is not None:
            z = self.scaler(z)
        if self._obs_rms is not None:
            mean, std = self._obs_rms
            z = np.clip((z - mean) / std, -self._clip_obs, self._clip_obs)
        return z

    def policy_action(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """The network's action in [-1, 1] for raw observations ``(21,)`` or ``(N, 21)``."""
        z = self.policy_observation(obs)
        if deterministic and self._mlp is not None:
            h = z
            for w, b, act in self._mlp:
                h = h @ w.T + b
                if act is not None:
                    h = act(h)
            return np.clip(h, -1.0, 1.0).astype(np.float32)
        action, _ = self.model.predict(z.astype(np.float32), deterministic=deterministic)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def _observation(self, obs) -> np.ndarray:
        """``obs`` as float64, checked to be one ``(21,)`` observation or a batch ``(N, 21)``."""
        obs = np.asarray(obs, dtype=np.float64)
        if obs.shape[-1] != OBS_SIZE or obs.ndim not in (1, 2):
            raise ValueError(f"{type(self).__name__}.predict: observation of shape {obs.shape}, "
                             f"expected ({OBS_SIZE},) or (N, {OBS_SIZE})")
        return obs

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = False):
        """stable-baselines3's ``predict``: ``(actions, state)`` for one or a batch of observations."""
        return self.policy_action(self._observation(obs), deterministic), state

    def __repr__(self) -> str:
        return f"{type(self).__name__}(path={str(self.path)!r})"


class ResidualPPOAgent(PPOAgent):
    """The fuzzy SMC plus a learned PPO correction: ``clip(a_fsmc + fraction * a_ppo, -1, 1)``.

    ``fraction`` (of the torque limit) and the base controller are read from ``agent.json``.
    """

    name = "ppo-residual"
    default_path = model_dir("ppo-residual")

    def __init__(self, env: gym.Env | None = None, path: str | Path | None = None, *, controller=None, **kwargs):
        super().__init__(env, path, **kwargs)
        residual = self.meta.get("residual")
        if not residual:
            raise ValueError(f"model at {self.path} is not a residual model (agent.json has no 'residual' entry)")
        self.fraction = _check_fraction(residual.get("fraction"), "agent.json: residual.fraction")
        if controller is None:
            if env is None:
                raise ValueError("ResidualPPOAgent needs the env (its fuzzy SMC is built from the env's nominal model)")
            controller = make_base_controller(env, residual.get("base", "fsmc"), **residual.get("base_kwargs", {}))
        self.controller = controller

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = False):
        obs = self._observation(obs)
        base, state = self.controller.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        return residual_action(base, self.policy_action(obs, deterministic), self.fraction), state


def load_agent(env: gym.Env | None, path: str | Path, **kwargs) -> PPOAgent:
    """:class:`ResidualPPOAgent` or :class:`PPOAgent`, whichever the model folder holds."""
    _, folder = _resolve(path)
    meta_file = folder / META_FILE
    meta = json.loads(meta_file.read_text()) if meta_file.is_file() else {}
    cls = ResidualPPOAgent if meta.get("residual") else PPOAgent
    return cls(env, path, **kwargs)
