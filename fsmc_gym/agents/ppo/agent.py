"""The PPO agents: trained stable-baselines3 policies behind the classical agents' ``predict``.

* :class:`PPOAgent` (``"ppo"``): an MLP policy on the scaled observation, nothing else. Its action
  is the normalized joint torque itself (from scratch: no model, no feed-forward).
* :class:`ResidualPPOAgent` (``"ppo-residual"``): the fuzzy sliding-mode controller (``"fsmc"``)
  plus a learned correction, ``a = clip(a_fsmc + fraction * a_ppo, -1, 1)``
  (:func:`fsmc_gym.agents.ppo.residual.residual_action`), exactly what the training VecEnv applies.

Both act on the paper arm (``TaskSpaceTwoLink-v0``) or on any arm of the family (``TaskSpaceArm-v0``):
the sizes ``(n, m)`` are the observation scaling's (``agent.json``; the paper arm's 2, 2 when it
names none), the env's observation ``(3 n + 7 m + 1,)`` and action ``(n,)`` are checked against them,
and a model trained on a named arm (``agent.json`` ``"arm"``) refuses an env of another arm.

Both load a model folder (:mod:`fsmc_gym.agents.ppo.folder`) without unpickling anything. The observation
goes through the fixed :class:`fsmc_gym.envs.scaling.ObservationScaler` of ``agent.json``, then the
optional VecNormalize statistics of ``vecnormalize.npz``, then the network. Deterministic actions
are computed by a numpy copy of the policy's mean network (tens of microseconds for one
observation); stochastic actions go through SB3's ``predict``. Both paths are tested equal.
"""

from __future__ import annotations

import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch.nn as nn
from stable_baselines3.common.torch_layers import FlattenExtractor

from fsmc_gym.agents.fingerprint import UnkeyableAgent, object_fingerprint
from fsmc_gym.agents.model_files import META_FILE, ModelFolderError, folder_fingerprint, residual_base
from fsmc_gym.agents.ppo.folder import action_space, load_model, read_meta, read_normalization, resolve
from fsmc_gym.agents.ppo.normalization import ObservationNormalization
from fsmc_gym.agents.ppo.residual import check_fraction, make_base_controller, residual_action
from fsmc_gym.sim.observation import observation_size, observation_slices
from fsmc_gym.util.resources import model_dir
from fsmc_gym.envs.scaling import ObservationScaler

__all__ = ["PPOAgent", "ResidualPPOAgent", "load_agent"]

_ACTIVATIONS = {nn.Tanh: np.tanh, nn.ReLU: lambda z: np.maximum(z, 0.0), nn.Identity: lambda z: z}


def _numpy_mlp(policy) -> list | None:
    """The deterministic action network as ``[(W, b, activation), ...]`` in numpy, or ``None``."""
    if not isinstance(policy.pi_features_extractor, FlattenExtractor) or getattr(policy, "squash_output", False):
        return None
    layers: list = []
    for module in policy.mlp_extractor.policy_net:
        if isinstance(module, nn.Linear):
            layers.append([module.weight.detach().cpu().numpy().astype(np.float64),
                           module.bias.detach().cpu().numpy().astype(np.float64), None])
        elif type(module) in _ACTIVATIONS and layers:
            layers[-1][2] = _ACTIVATIONS[type(module)]
        else:
            return None
    net = policy.action_net
    if not isinstance(net, nn.Linear):
        return None
    layers.append([net.weight.detach().cpu().numpy().astype(np.float64),
                   net.bias.detach().cpu().numpy().astype(np.float64), None])
    return [tuple(layer) for layer in layers]


def _check_torque_limit(meta: dict, where: Path) -> None:
    """``agent.json``'s ``torque_limit``: absent, or one positive finite number per joint (or one for all);
    :class:`ModelFolderError` naming the file and the key (``"abc"`` was a numpy traceback)."""
    value = meta.get("torque_limit")
    if value is None:
        return
    numbers = value if isinstance(value, list) else [value]
    if not numbers or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0
                              for v in numbers):
        raise ModelFolderError(f"{where}: torque_limit must be a positive number or a list of them [N m], "
                               f"got {str(value)[:80]!r}")


class PPOAgent:
    """A trained PPO policy (an MLP on the scaled observation) behind the agents' ``predict``.

    ``PPOAgent(env, path)`` loads the model folder ``path`` (or the ``model.zip`` inside one;
    default the shipped ``models/ppo``). ``env`` is the env the agent will act in: it checks the
    shapes and the torque limit and keeps only the spaces (never the env: no way to the true arm).
    ``model``, ``normalization`` and ``meta`` instead of a path build an agent from a model in
    memory (training's evaluations). ``predict(obs)`` takes one ``(21,)`` observation or a batch
    ``(N, 21)`` (another arm's: ``3 n + 7 m + 1`` values) and returns ``(actions in [-1, 1], None)``
    like stable-baselines3.
    """

    name = "ppo"
    default_path = model_dir("ppo")

    def __init__(self, env: gym.Env | None = None, path: str | Path | None = None, *, model=None,
                 normalization: ObservationNormalization | None = None, meta: dict | None = None,
                 device: str = "cpu"):
        if model is None:
            model_file, self.path = resolve(self.default_path if path is None else path)
            meta = read_meta(self.path)
            _check_torque_limit(meta, self.path / META_FILE)
            self._check_meta(meta)  # before the model is loaded: a bad folder is refused at once
            self.scaler = self._scaler(meta, self.path)
            self._sizes()
            space = self._policy_space()
            normalization = read_normalization(self.path, meta, space.shape[0])
            model = load_model(model_file, space, device=device, actions=action_space(self.n))
        else:
            self.path = None
            self._check_meta(meta or {})
            self.scaler = self._scaler(meta or {}, None)
            self._sizes()
            if model.observation_space.shape != self._policy_space().shape:
                raise ValueError(f"the model expects observations of shape {model.observation_space.shape}, "
                                 f"its observation scaling gives {self._policy_space().shape}")
        self.meta = dict(meta or {})
        self.model = model
        self.normalization = normalization
        # of the env only its spaces are kept (no reference to it: the agent never reaches the true arm)
        self.observation_space = self.action_space = None
        self.torque_gain = None
        """The trained torque limit over the env's, per joint (None: the same): on weaker drives the policy
        commands the torques it learned, ``a u_trained``, which the env's limit then clips."""
        if env is not None:
            self._check_env(env)
            self.observation_space, self.action_space = env.observation_space, env.action_space
        self._mlp = _numpy_mlp(model.policy)

    def _sizes(self) -> None:
        """The arm's ``n`` joints and ``m`` task axes (the scaling's; the paper arm's without one) and
        what follows from them: the observation's size and its named slices."""
        self.n, self.m = (self.scaler.n, self.scaler.m) if self.scaler is not None else (2, 2)
        self.obs_size = observation_size(self.n, self.m)
        self.obs_slices = observation_slices(self.n, self.m)

    def _check_meta(self, meta: dict) -> None:
        """Check what of ``agent.json`` this class needs beyond the scaling (the residual's entry)."""

    @staticmethod
    def _scaler(meta: dict, folder: Path | None) -> ObservationScaler | None:
        if "observation_scaling" not in meta:
            return None
        where = f"{folder / 'agent.json'}: observation_scaling" if folder else "observation_scaling"
        try:
            return ObservationScaler.from_dict(meta["observation_scaling"], where=where)
        except ValueError as exc:
            raise ModelFolderError(str(exc)) from None

    def _policy_space(self) -> gym.spaces.Box:
        if self.scaler is not None:
            return self.scaler.observation_space()
        return gym.spaces.Box(-np.inf, np.inf, (self.obs_size,), np.float64)

    def _check_env(self, env: gym.Env) -> None:
        if tuple(env.observation_space.shape) != (self.obs_size,) or tuple(env.action_space.shape) != (self.n,):
            raise ValueError(f"{type(self).__name__}: env has observation shape {env.observation_space.shape} "
                             f"and action shape {env.action_space.shape}; the model ({self.n} joints, {self.m} task "
                             f"axes) expects ({self.obs_size},) and ({self.n},)")
        arm = self.meta.get("arm")
        env_arm = getattr(getattr(env.unwrapped, "true_arm", None), "name", None)
        if arm is not None and env_arm is not None and arm != env_arm:
            raise ValueError(f"{type(self).__name__}: model trained on arm {arm!r} (agent.json), the env's arm is "
                             f"{env_arm!r}")
        trained = self.meta.get("torque_limit")
        limit = getattr(env.unwrapped, "torque_limit", trained)
        if trained is not None and not np.allclose(trained, limit):  # the same torque commands, the env's drives
            self.torque_gain = np.broadcast_to(np.asarray(trained, dtype=np.float64), (self.n,)) / np.asarray(
                limit, dtype=np.float64)

    # ------------------------------------------------------------------ preprocessing
    def policy_observation(self, obs: np.ndarray) -> np.ndarray:
        """The observation as the network sees it: scaled, then normalized (when trained so)."""
        z = np.asarray(obs, dtype=np.float64)
        if self.scaler is not None:
            z = self.scaler(z)
        if self.normalization is not None:
            z = self.normalization(z)
        return z

    def policy_action(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """The network's action in [-1, 1] for raw observations ``(size,)`` or ``(N, size)``: float64 on the
        deterministic path, which evaluates the network in float64 (a float32 action would round the
        torque to about 1e-4 N m, chattering that is not the policy's), float32 from SB3's sampling."""
        z = self.policy_observation(obs)
        if deterministic and self._mlp is not None:
            h = z
            for w, b, act in self._mlp:
                h = h @ w.T + b
                if act is not None:
                    h = act(h)
            return np.clip(h, -1.0, 1.0)
        action, _ = self.model.predict(z.astype(np.float32), deterministic=deterministic)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def _observation(self, obs) -> np.ndarray:
        """``obs`` as float64, checked to be one ``(size,)`` observation or a batch ``(N, size)`` whose
        entries the policy reads are finite (``ValueError`` naming them, as the classical agents)."""
        obs = np.asarray(obs, dtype=np.float64)
        size = self.obs_size
        if obs.shape[-1:] != (size,) or obs.ndim not in (1, 2):
            raise ValueError(f"{type(self).__name__}.predict: observation of shape {obs.shape}, "
                             f"expected ({size},) or (N, {size})")
        if not np.isfinite(obs.sum()):
            read = self.scaler.index if self.scaler is not None else np.arange(size)
            bad = read[~np.all(np.isfinite(obs.reshape(-1, size)[:, read]), axis=0)]
            if bad.size:
                names = [f"{name}[{i - sl.start}]" for i in bad.tolist() for name, sl in self.obs_slices.items()
                         if sl.start <= i < sl.stop]
                raise ValueError(f"{type(self).__name__}.predict: observation entries {names} are not finite; "
                                 "a policy cannot act on them (reset the env)")
        return obs

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = False):
        """stable-baselines3's ``predict``: ``(actions, state)`` for one or a batch of observations (on an
        env of another torque limit, the trained torques as the env's actions: :attr:`torque_gain`)."""
        action = self.policy_action(self._observation(obs), deterministic)
        if self.torque_gain is not None:
            action = np.clip(action * self.torque_gain, -1.0, 1.0).astype(action.dtype, copy=False)
        return action, state

    def fingerprint(self) -> dict:
        """What this agent is, for the leaderboard's cell key (:mod:`fsmc_gym.agents.fingerprint`): every
        file its model folder loads; :class:`UnkeyableAgent` for a model built in memory."""
        if self.path is None:
            raise UnkeyableAgent(f"{type(self).__name__} built from a model in memory (no model folder to key)")
        return {"folder": folder_fingerprint(self.path)}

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
        if controller is None:
            if env is None:
                raise ValueError("ResidualPPOAgent needs the env (its fuzzy SMC is built from the env's nominal model)")
            try:
                controller = make_base_controller(env, self.base, **self.base_kwargs)
            except ValueError as exc:
                raise ModelFolderError(f"{self._where}: residual.base {self.base!r}: {exc}") from None
        self.controller = controller

    def _check_meta(self, meta: dict) -> None:
        """The ``residual`` entry: its ``fraction`` in (0, 1] and its ``base``, a classical gain file
        (:func:`fsmc_gym.agents.model_files.residual_base`), checked before the model is loaded."""
        self._where = f"{self.path / 'agent.json'}" if self.path else "agent.json"
        residual = meta.get("residual")
        if not isinstance(residual, dict):
            raise ModelFolderError(f"{self._where}: not a residual model (no 'residual' entry)")
        try:
            self.fraction = check_fraction(residual.get("fraction"), f"{self._where}: residual.fraction")
        except ValueError as exc:
            raise ModelFolderError(str(exc)) from None
        self.base, self.base_kwargs = residual_base(meta, self._where)

    def fingerprint(self) -> dict:
        """The folder's files and the base controller this agent adds its correction to."""
        return {**super().fingerprint(), "controller": object_fingerprint(self.controller, "the base controller")}

    def predict(self, obs, state=None, episode_start=None, deterministic: bool = False):
        obs = self._observation(obs)
        base, state = self.controller.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        fraction = self.fraction if self.torque_gain is None else self.fraction * self.torque_gain  # of the trained limit
        return residual_action(base, self.policy_action(obs, deterministic), fraction), state


def load_agent(env: gym.Env | None, path: str | Path, **kwargs) -> PPOAgent:
    """:class:`ResidualPPOAgent` or :class:`PPOAgent`, whichever the model folder holds."""
    _, folder = resolve(path)
    cls = ResidualPPOAgent if read_meta(folder).get("residual") else PPOAgent
    return cls(env, path, **kwargs)
