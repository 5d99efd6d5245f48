"""Train the learned agents (PPO, residual PPO) with stable-baselines3 from rl-zoo3-style YAML.

``train_from_config(algo, config_path)`` is what ``fsmc-gym train ppo --config configs/agents/ppo.yaml``
runs. The YAML holds rl-zoo3's hyper-parameter keys, optionally under the env id
(``TaskSpaceTwoLink-v0: {...}``)::

    n_envs, n_timesteps, policy, normalize, policy_kwargs, learning_rate, n_steps, batch_size,
    n_epochs, gamma, gae_lambda, clip_range, clip_range_vf, normalize_advantage, ent_coef, vf_coef,
    max_grad_norm, use_sde, sde_sample_freq, target_kl, seed, device

plus this project's keys (:data:`PROJECT_KEYS`):

* ``scenario`` (name or YAML path) and ``env_kwargs`` (scenario overrides, e.g. ``horizon: 3``,
  ``reward: {error_scale: 0.001}``), ``backend``, ``vec_env`` (``auto``: the native batched env of
  :mod:`fsmc_gym.sb3` when present, else ``dummy``);
* ``observation_scaling`` (per-slice scales, see :class:`agents.learned.ObservationScaler`) and
  ``observation_clip``;
* ``residual`` (``ppo-residual`` only): ``{fraction, base, base_kwargs, zero_init}``;
* ``eval``: ``{freq, scenarios, seeds, horizon, best_metric, max_hf_share, max_chattering_ratio,
  keep}``, the evaluation callback that runs the deterministic policy through whole episodes with
  :func:`fsmc_gym.metrics.run_episode` and logs RMSE, max error, torque TV rate and HF power share
  to TensorBoard and ``eval.csv``. The kept ("best") model has the lowest mean ``best_metric`` (one
  of the lower-is-better :data:`BEST_METRICS`, default ``rmse``) over all eval episodes among the
  evaluations where no episode terminated or chattered: HF power share
  above ``max_hf_share``, or TV rate / HF share above ``max_chattering_ratio`` times the fuzzy
  SMC's on the same episode. ``seeds`` is a list or a mapping scenario -> list;
* ``checkpoint_freq`` [timesteps].

Unknown keys and bad values raise ``ValueError`` naming the key and the file.

Outputs in ``out`` (default ``models/ppo`` or ``models/ppo_residual``): ``model.zip``,
``vecnormalize.pkl``, ``agent.json`` (what :class:`agents.learned.PPOAgent` loads; the best
evaluated model, or the final one with ``eval.keep: final``), ``final/`` (the last model),
``config.yaml`` (the resolved config), ``eval.csv`` and ``learning_curve.png`` (eval metrics vs
timesteps), ``train_info.json`` (wall time, timesteps, versions), and, not meant for version
control, ``tb/`` (TensorBoard) and ``checkpoints/``.
"""

from __future__ import annotations

import ast
import copy
import csv
import json
import math
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import gymnasium as gym
import numpy as np
import yaml

from agents.learned import (META_FILE, MODEL_FILE, VECNORM_FILE, ObservationScaler, PPOAgent, ResidualPPOAgent,
                            _check_fraction, make_base_controller, residual_action)
from fsmc_gym.files import json_default, read_mapping
from fsmc_gym.metrics import run_episode
from fsmc_gym.sb3 import make_sb3_vec_env
from fsmc_gym.scenario import load_scenario
from fsmc_gym.resources import model_dir

__all__ = ["TrainConfig", "load_config", "train_from_config", "plot_learning_curve", "make_training_env",
           "evaluation_table", "reference_metrics",
           "ALGOS", "PPO_KEYS", "ZOO_KEYS", "PROJECT_KEYS"]

ENV_ID = "TaskSpaceTwoLink-v0"
ALGOS = ("ppo", "ppo-residual")
#: Keyword arguments of ``stable_baselines3.PPO`` accepted in the YAML.
PPO_KEYS = ("learning_rate", "n_steps", "batch_size", "n_epochs", "gamma", "gae_lambda", "clip_range",
            "clip_range_vf", "normalize_advantage", "ent_coef", "vf_coef", "max_grad_norm", "use_sde",
            "sde_sample_freq", "target_kl", "device")
#: rl-zoo3's own keys.
ZOO_KEYS = ("n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs", "seed", "env_kwargs")
#: This project's keys.
PROJECT_KEYS = ("scenario", "backend", "vec_env", "observation_scaling", "observation_clip", "residual", "eval",
                "checkpoint_freq")
EVAL_KEYS = ("freq", "scenarios", "seeds", "horizon", "best_metric", "max_hf_share", "max_chattering_ratio", "keep")
RESIDUAL_KEYS = ("fraction", "base", "base_kwargs", "zero_init")
NORMALIZE_KEYS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon")
METRIC_COLUMNS = ("rmse", "max_abs_error", "max_abs_error_x", "max_abs_error_y", "torque_tv_rate_1",
                  "torque_tv_rate_2", "hf_power_share_1", "hf_power_share_2", "saturated_share",
                  "episode_return", "episode_length", "terminated")
#: The metrics ``eval.best_metric`` may name: lower is better for each (the best model has the lowest
#: mean); ``episode_return``, ``episode_length`` and ``terminated`` are logged but not selectable.
BEST_METRICS = ("rmse", "max_abs_error", "max_abs_error_x", "max_abs_error_y", "torque_tv_rate_1",
                "torque_tv_rate_2", "hf_power_share_1", "hf_power_share_2", "saturated_share")


# ------------------------------------------------------------------------------------------ config
def _safe_eval(text: str, where: str) -> Any:
    """Evaluate rl-zoo3's ``"dict(log_std_init=-2, net_arch=[64, 64])"`` strings without ``eval``.

    Literals, lists, tuples, dicts, ``dict(...)``, unary minus, arithmetic on numbers and
    ``nn.<Module>`` / ``th.nn.<Module>`` / ``torch.nn.<Module>`` (activation classes) only.
    """
    import torch.nn as nn

    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"{where}: cannot parse {text!r}: {exc.msg}") from None

    def ev(node):
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [ev(e) for e in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.Dict):
            return {ev(k): ev(v) for k, v in zip(node.keys, node.values)}
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = ev(node.operand)
            return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.BinOp) and isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow)):
            a, b = ev(node.left), ev(node.right)
            if not all(isinstance(v, (int, float)) for v in (a, b)):
                raise ValueError(f"{where}: arithmetic on non-numbers in {text!r}")
            return {ast.Add: a.__add__, ast.Sub: a.__sub__, ast.Mult: a.__mul__, ast.Div: a.__truediv__,
                    ast.Pow: a.__pow__}[type(node.op)](b)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "dict" and not node.args:
            return {kw.arg: ev(kw.value) for kw in node.keywords}
        if isinstance(node, ast.Attribute):
            chain = []
            cur = node
            while isinstance(cur, ast.Attribute):
                chain.append(cur.attr)
                cur = cur.value
            if isinstance(cur, ast.Name):
                chain.append(cur.id)
            chain = chain[::-1]
            if chain[:-1] in (["nn"], ["th", "nn"], ["torch", "nn"]) and isinstance(getattr(nn, chain[-1], None), type):
                return getattr(nn, chain[-1])
        raise ValueError(f"{where}: unsupported expression {ast.unparse(node)!r} in {text!r} "
                         f"(allowed: literals, dict(...), nn.<Module>)")

    return ev(tree.body)


def _schedule(value: Any, where: str) -> float | Callable[[float], float]:
    """A positive float, or rl-zoo3's ``"lin_<x>"`` (linear decay from x to 0)."""
    if isinstance(value, str) and value.startswith("lin_"):
        try:
            start = float(value[4:])
        except ValueError:
            raise ValueError(f"{where} must be a positive number or 'lin_<number>', got {value!r}") from None
        if not start > 0:
            raise ValueError(f"{where} must be positive, got {value!r}")
        return _LinearSchedule(start)
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise ValueError(f"{where} must be a positive number or 'lin_<number>', got {value!r}") from None
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value <= 0:
        raise ValueError(f"{where} must be a positive number or 'lin_<number>', got {value!r}")
    return float(value)


class _LinearSchedule:
    """``progress_remaining * start`` (picklable, so saved models keep their schedules)."""

    def __init__(self, start: float):
        self.start = start

    def __call__(self, progress_remaining: float) -> float:
        return progress_remaining * self.start

    def __repr__(self) -> str:
        return f"lin_{self.start}"


def _int(value: Any, where: str, minimum: int = 1) -> int:
    if isinstance(value, str):  # PyYAML reads 1e6 (no sign in the exponent) as a string
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value != int(value) or value < minimum:
        raise ValueError(f"{where} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _number(value: Any, where: str, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False,
            hi_open: bool = False) -> float:
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value < lo or value > hi or (lo_open and value == lo) or (hi_open and value == hi):
        lo_b, hi_b = "(" if lo_open else "[", ")" if hi_open else "]"
        raise ValueError(f"{where} must be a number in {lo_b}{lo}, {hi}{hi_b}, got {value!r}")
    return float(value)


def _bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{where} must be true or false, got {value!r}")
    return value


def _mapping(value: Any, where: str, known: tuple | None = None) -> dict:
    if isinstance(value, str):
        value = _safe_eval(value, where)
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise ValueError(f"{where} must be a mapping, got {value!r}")
    if known is not None:
        unknown = sorted(set(value) - set(known))
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown}; known: {sorted(known)}")
    return dict(value)


@dataclass
class TrainConfig:
    """A validated training config (see the module docstring for the keys)."""

    algo: str
    source: str
    n_envs: int = 8
    n_timesteps: int = 1_000_000
    policy: str = "MlpPolicy"
    normalize: dict = field(default_factory=dict)  # VecNormalize kwargs; {} with use_normalize False: none
    use_normalize: bool = False
    policy_kwargs: dict = field(default_factory=dict)
    ppo_kwargs: dict = field(default_factory=dict)
    seed: int = 0
    scenario: str = "paper"
    env_kwargs: dict = field(default_factory=dict)
    backend: str = "analytic"
    vec_env: str = "auto"
    observation_scaling: dict | None = None
    observation_clip: float | None = 100.0
    residual: dict | None = None
    eval: dict = field(default_factory=dict)
    checkpoint_freq: int = 0
    raw: dict = field(default_factory=dict)

    def scaler(self) -> ObservationScaler:
        return ObservationScaler(self.observation_scaling, clip=self.observation_clip,
                                 where=f"{self.source}: observation_scaling")


def load_config(algo: str, path: str | Path) -> TrainConfig:
    """Read and validate a training YAML; ``ValueError`` names the bad key and the file."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; known: {list(ALGOS)}")
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"training config {path} does not exist")
    src = str(path)
    data = read_mapping(path, ValueError, "hyper-parameters")
    if set(data) == {ENV_ID} or (len(data) == 1 and isinstance(next(iter(data.values())), dict)
                                 and next(iter(data)) not in ZOO_KEYS + PPO_KEYS + PROJECT_KEYS):
        env_id = next(iter(data))
        if env_id != ENV_ID:
            raise ValueError(f"{src}: config is for env {env_id!r}, expected {ENV_ID!r} (or no env id level)")
        data = data[env_id] or {}
    known = set(PPO_KEYS) | set(ZOO_KEYS) | set(PROJECT_KEYS)
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"{src}: unknown key(s) {unknown}; known keys: {sorted(known)}")
    cfg = TrainConfig(algo=algo, source=src, raw=copy.deepcopy(data))
    w = lambda key: f"{src}: {key}"  # noqa: E731
    if "n_envs" in data:
        cfg.n_envs = _int(data["n_envs"], w("n_envs"))
    if "n_timesteps" in data:
        cfg.n_timesteps = _int(data["n_timesteps"], w("n_timesteps"))
    if "policy" in data:
        if data["policy"] != "MlpPolicy":
            raise ValueError(f"{w('policy')} must be 'MlpPolicy' (the observation is a flat vector), got {data['policy']!r}")
    if "normalize" in data:
        norm = data["normalize"]
        if isinstance(norm, str) and norm.strip() in ("True", "False"):
            norm = norm.strip() == "True"
        if isinstance(norm, bool):
            cfg.use_normalize, cfg.normalize = norm, {}
        else:
            cfg.normalize = _mapping(norm, w("normalize"), NORMALIZE_KEYS)
            cfg.use_normalize = True
            for key in ("norm_obs", "norm_reward"):
                if key in cfg.normalize:
                    _bool(cfg.normalize[key], w(f"normalize.{key}"))
            for key in ("clip_obs", "clip_reward", "epsilon"):
                if key in cfg.normalize:
                    cfg.normalize[key] = _number(cfg.normalize[key], w(f"normalize.{key}"), 0, lo_open=True)
            if "gamma" in cfg.normalize:
                cfg.normalize["gamma"] = _number(cfg.normalize["gamma"], w("normalize.gamma"), 0, 1, lo_open=True)
    if "policy_kwargs" in data:
        cfg.policy_kwargs = _mapping(data["policy_kwargs"], w("policy_kwargs"))
        pk = cfg.policy_kwargs
        if "log_std_init" in pk:
            pk["log_std_init"] = _number(pk["log_std_init"], w("policy_kwargs.log_std_init"), -20, 5)
        if "net_arch" in pk:
            arch = pk["net_arch"]
            ok = (isinstance(arch, list) and all(isinstance(n, int) and n > 0 for n in arch)) or (
                isinstance(arch, dict) and set(arch) <= {"pi", "vf"}
                and all(isinstance(v, list) and all(isinstance(n, int) and n > 0 for n in v) for v in arch.values()))
            if not ok:
                raise ValueError(f"{w('policy_kwargs.net_arch')} must be a list of positive layer sizes or "
                                 f"dict(pi=[...], vf=[...]), got {arch!r}")
        from stable_baselines3.common.policies import ActorCriticPolicy
        import inspect

        allowed = set(inspect.signature(ActorCriticPolicy.__init__).parameters) - {
            "self", "observation_space", "action_space", "lr_schedule", "use_sde"}
        bad = sorted(set(pk) - allowed)
        if bad:
            raise ValueError(f"{src}: policy_kwargs: unknown key(s) {bad}; known: {sorted(allowed)}")
    ppo: dict = {}
    for key in ("learning_rate", "clip_range"):
        if key in data:
            ppo[key] = _schedule(data[key], w(key))
    for key in ("n_steps", "batch_size", "n_epochs"):
        if key in data:
            ppo[key] = _int(data[key], w(key), minimum=2 if key == "batch_size" else 1)
    for key in ("gamma", "gae_lambda"):
        if key in data:
            ppo[key] = _number(data[key], w(key), 0, 1, lo_open=True)
    for key in ("ent_coef", "vf_coef"):
        if key in data:
            ppo[key] = _number(data[key], w(key), 0)
    if "max_grad_norm" in data:
        ppo["max_grad_norm"] = _number(data["max_grad_norm"], w("max_grad_norm"), 0, lo_open=True)
    for key in ("clip_range_vf", "target_kl"):
        if key in data and data[key] is not None:
            ppo[key] = _number(data[key], w(key), 0, lo_open=True)
    for key in ("use_sde", "normalize_advantage"):
        if key in data:
            ppo[key] = _bool(data[key], w(key))
    if "sde_sample_freq" in data:
        ppo["sde_sample_freq"] = _int(data["sde_sample_freq"], w("sde_sample_freq"), minimum=-1)
    if "device" in data:
        if data["device"] not in ("cpu", "auto", "cuda"):
            raise ValueError(f"{w('device')} must be 'cpu', 'cuda' or 'auto', got {data['device']!r}")
        ppo["device"] = data["device"]
    ppo.setdefault("device", "cpu")
    n_steps = ppo.get("n_steps", 2048)
    if ppo.get("batch_size", 64) > n_steps * cfg.n_envs:
        raise ValueError(f"{w('batch_size')} {ppo.get('batch_size', 64)} exceeds n_steps * n_envs = {n_steps * cfg.n_envs}")
    cfg.ppo_kwargs = ppo
    if "seed" in data:
        cfg.seed = _int(data["seed"], w("seed"), minimum=0)
    if "scenario" in data:
        if not isinstance(data["scenario"], str):
            raise ValueError(f"{w('scenario')} must be a scenario name or YAML path, got {data['scenario']!r}")
        cfg.scenario = data["scenario"]
    if "env_kwargs" in data:
        cfg.env_kwargs = _mapping(data["env_kwargs"], w("env_kwargs"))
    if "backend" in data:
        if data["backend"] not in ("analytic", "pymunk"):
            raise ValueError(f"{w('backend')} must be 'analytic' or 'pymunk', got {data['backend']!r}")
        cfg.backend = data["backend"]
    if "vec_env" in data:
        if data["vec_env"] not in ("auto", "native", "dummy"):
            raise ValueError(f"{w('vec_env')} must be 'auto', 'native' or 'dummy', got {data['vec_env']!r}")
        cfg.vec_env = data["vec_env"]
    if "observation_scaling" in data:
        cfg.observation_scaling = _mapping(data["observation_scaling"], w("observation_scaling"))
    if "observation_clip" in data:
        clip = data["observation_clip"]
        cfg.observation_clip = None if clip is None else _number(clip, w("observation_clip"), 0, lo_open=True)
    cfg.scaler()  # validates the scaling entries
    if algo == "ppo-residual":
        res = _mapping(data.get("residual", {}), w("residual"), RESIDUAL_KEYS)
        res["fraction"] = _check_fraction(res.get("fraction", 0.05), w("residual.fraction"))
        res.setdefault("base", "fsmc")
        if not isinstance(res["base"], str):
            raise ValueError(f"{w('residual.base')} must be an agent name, got {res['base']!r}")
        res["base_kwargs"] = _mapping(res.get("base_kwargs", {}), w("residual.base_kwargs"))
        res["zero_init"] = _bool(res.get("zero_init", True), w("residual.zero_init"))
        cfg.residual = res
    elif "residual" in data:
        raise ValueError(f"{w('residual')} is only valid for algo 'ppo-residual' (this run trains {algo!r})")
    ev = _mapping(data.get("eval", {}), w("eval"), EVAL_KEYS)
    ev["freq"] = _int(ev.get("freq", 50_000), w("eval.freq"), minimum=0)
    scen = ev.get("scenarios", ["paper"])
    if isinstance(scen, str):
        scen = [scen]
    if not isinstance(scen, list) or not scen or not all(isinstance(s, str) for s in scen):
        raise ValueError(f"{w('eval.scenarios')} must be a non-empty list of scenario names, got {scen!r}")
    ev["scenarios"] = scen
    seeds = ev.get("seeds", [0])
    if not isinstance(seeds, dict):
        seeds = {name: seeds for name in scen}
    unknown = sorted(set(seeds) - set(scen))
    if unknown:
        raise ValueError(f"{w('eval.seeds')}: scenario(s) {unknown} are not in eval.scenarios {scen}")
    for name in scen:
        ss = seeds.get(name, [0])
        if isinstance(ss, int) and not isinstance(ss, bool):
            ss = [ss]
        if not isinstance(ss, list) or not ss or not all(isinstance(v, int) and not isinstance(v, bool) for v in ss):
            raise ValueError(f"{w('eval.seeds')} must be a non-empty list of integers (or a mapping of scenario "
                             f"to such lists), got {ss!r} for {name!r}")
        seeds[name] = ss
    ev["seeds"] = seeds
    if "max_hf_share" in ev and ev["max_hf_share"] is not None:
        ev["max_hf_share"] = _number(ev["max_hf_share"], w("eval.max_hf_share"), 0, 1, lo_open=True)
    ev.setdefault("max_hf_share", None)
    if ev.get("max_chattering_ratio") is not None:
        ev["max_chattering_ratio"] = _number(ev["max_chattering_ratio"], w("eval.max_chattering_ratio"), 0, lo_open=True)
    ev.setdefault("max_chattering_ratio", None)
    if ev.get("horizon") is not None:
        ev["horizon"] = _number(ev["horizon"], w("eval.horizon"), 0, lo_open=True)
    ev["best_metric"] = ev.get("best_metric", "rmse")
    if ev["best_metric"] not in BEST_METRICS:
        raise ValueError(f"{w('eval.best_metric')} must be one of the lower-is-better metrics {list(BEST_METRICS)}, "
                         f"got {ev['best_metric']!r}")
    ev["keep"] = ev.get("keep", "best")
    if ev["keep"] not in ("best", "final"):
        raise ValueError(f"{w('eval.keep')} must be 'best' or 'final', got {ev['keep']!r}")
    cfg.eval = ev
    if "checkpoint_freq" in data:
        cfg.checkpoint_freq = _int(data["checkpoint_freq"], w("checkpoint_freq"), minimum=0)
    # the scenario and its overrides must load (ScenarioError is a ValueError naming the key)

    try:
        load_scenario(cfg.scenario, **cfg.env_kwargs)
        for name in ev["scenarios"]:
            load_scenario(name, **({"horizon": ev["horizon"]} if ev.get("horizon") else {}))
    except ValueError as exc:
        raise ValueError(f"{src}: scenario / env_kwargs: {exc}") from None
    return cfg


# ------------------------------------------------------------------------------------ environments
def _vec_wrappers():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class VecResidual(VecEnvWrapper):
        """The envs as the residual policy sees them: its action is a correction to the base controller's.

        At each step the controller's actions ``a_fsmc`` for the latest (raw) observations are computed
        and the envs receive ``residual_action(a_fsmc, a, fraction)``; observations, rewards and infos
        pass through unchanged.
        """

        def __init__(self, venv, controller, fraction: float):
            super().__init__(venv)
            self.controller, self.fraction = controller, fraction
            self._obs = None
            self._start = np.ones(venv.num_envs, dtype=bool)

        def reset(self):
            self._obs = self.venv.reset()
            self._start[:] = True
            return self._obs

        def step_async(self, actions):
            base, _ = self.controller.predict(np.asarray(self._obs), state=None, episode_start=self._start,
                                              deterministic=True)
            self.venv.step_async(residual_action(base, actions, self.fraction))

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            self._obs, self._start = obs, np.asarray(dones, dtype=bool).copy()
            return obs, rewards, dones, infos

    class VecScaledObservation(VecEnvWrapper):
        """Applies an :class:`agents.learned.ObservationScaler` to the envs' observations (terminal
        observations included)."""

        def __init__(self, venv, scaler: ObservationScaler):
            super().__init__(venv, observation_space=scaler.observation_space())
            self.scaler = scaler

        def reset(self):
            return self.scaler(self.venv.reset()).astype(np.float32)

        def step_wait(self):
            obs, rewards, dones, infos = self.venv.step_wait()
            for info in infos:
                if info.get("terminal_observation") is not None:
                    info["terminal_observation"] = self.scaler(info["terminal_observation"]).astype(np.float32)
            return self.scaler(obs).astype(np.float32), rewards, dones, infos

    return VecResidual, VecScaledObservation


def _base_vec_env(cfg: TrainConfig, n_envs: int, seed: int):
    """The un-wrapped batch of envs: the native adapter when available (``vec_env: auto``)."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    if cfg.vec_env in ("auto", "native"):
        venv = make_sb3_vec_env(n_envs, seed, scenario=cfg.scenario, backend=cfg.backend, monitor=False,
                                **cfg.env_kwargs)
        return venv, "native"
    fns = [lambda: gym.make(ENV_ID, scenario=cfg.scenario, backend=cfg.backend, **cfg.env_kwargs)] * n_envs
    venv = DummyVecEnv(fns)
    venv.seed(seed)
    return venv, "dummy"


def make_training_env(cfg: TrainConfig, seed: int | None = None, n_envs: int | None = None):
    """VecMonitor -> (residual) -> observation scaling -> VecNormalize over ``n_envs`` envs."""
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    seed = cfg.seed if seed is None else seed
    venv, kind = _base_vec_env(cfg, n_envs or cfg.n_envs, seed)
    venv = VecMonitor(venv)
    VecResidual, VecScaledObservation = _vec_wrappers()
    if cfg.residual is not None:
        probe = gym.make(ENV_ID, scenario=cfg.scenario, backend=cfg.backend, **cfg.env_kwargs)
        controller = make_base_controller(probe, cfg.residual["base"], **cfg.residual["base_kwargs"])
        venv = VecResidual(venv, controller, cfg.residual["fraction"])
    venv = VecScaledObservation(venv, cfg.scaler())
    if cfg.use_normalize:
        kwargs = {"gamma": cfg.ppo_kwargs.get("gamma", 0.99), **cfg.normalize}
        venv = VecNormalize(venv, **kwargs)
    venv.kind = kind
    return venv


def _meta(cfg: TrainConfig, scaler: ObservationScaler, torque_limit, timesteps: int) -> dict:
    import stable_baselines3

    return {"algo": cfg.algo, "observation_scaling": scaler.to_dict(), "residual": cfg.residual,
            "torque_limit": [float(v) for v in torque_limit], "train_scenario": cfg.scenario,
            "env_kwargs": cfg.env_kwargs, "config": cfg.source, "timesteps": int(timesteps),
            "stable_baselines3": stable_baselines3.__version__}


def save_agent(folder: Path, model, vecnormalize, meta: dict) -> None:
    """The folder :class:`agents.learned.PPOAgent` loads: model.zip, vecnormalize.pkl, agent.json."""
    folder.mkdir(parents=True, exist_ok=True)
    model.save(folder / MODEL_FILE)
    if vecnormalize is not None:
        vecnormalize.save(str(folder / VECNORM_FILE))
    (folder / META_FILE).write_text(json.dumps(meta, indent=2, default=json_default) + "\n")


def _in_memory_agent(cfg: TrainConfig, model, env, meta: dict, controller=None) -> PPOAgent:
    vecnorm = model.get_vec_normalize_env()
    if cfg.residual is not None:
        return ResidualPPOAgent(env, model=model, vecnormalize=vecnorm, meta=meta, controller=controller)
    return PPOAgent(env, model=model, vecnormalize=vecnorm, meta=meta)


# ---------------------------------------------------------------------------------------- callback
def _callback_class():
    from stable_baselines3.common.callbacks import BaseCallback

    class EvalMetricsCallback(BaseCallback):
        """Every ``freq`` timesteps: whole deterministic episodes on the eval scenarios, their metrics
        to TensorBoard (``eval/<scenario>/<metric>``) and to ``eval.csv``; the best model kept."""

        def __init__(self, cfg: TrainConfig, out: Path, meta_fn, t0: float, reference: dict | None = None):
            super().__init__()
            self.reference = (reference or {}).get("episodes", {})

            self.cfg, self.out, self.meta_fn, self.t0 = cfg, out, meta_fn, t0
            self.run_episode = run_episode
            ev = cfg.eval
            overrides = {"horizon": ev["horizon"]} if ev.get("horizon") else {}
            self.envs = {name: gym.make(ENV_ID, scenario=name, backend=cfg.backend, **overrides)
                         for name in ev["scenarios"]}
            self.controllers = {}
            if cfg.residual is not None:
                self.controllers = {name: make_base_controller(env, cfg.residual["base"], **cfg.residual["base_kwargs"])
                                    for name, env in self.envs.items()}
            self.csv_path = out / "eval.csv"
            self.rows: list[dict] = []
            self.best = math.inf
            self.best_step: int | None = None
            self.last_eval = -1

        def _on_training_start(self) -> None:
            self.evaluate()

        def _on_step(self) -> bool:
            freq = self.cfg.eval["freq"]
            if freq and self.num_timesteps - self.last_eval >= freq:
                self.evaluate()
            return True

        def _on_training_end(self) -> None:
            if self.num_timesteps != self.last_eval:
                self.evaluate()

        def evaluate(self) -> None:
            self.last_eval = self.num_timesteps
            meta = self.meta_fn(self.num_timesteps)
            ev = self.cfg.eval
            metric, scores, eligible = ev["best_metric"], [], True
            for name, env in self.envs.items():
                agent = _in_memory_agent(self.cfg, self.model, env, meta, self.controllers.get(name))
                per_seed = []
                for seed in ev["seeds"][name]:
                    rec = self.run_episode(agent, env, seed=seed, deterministic=True)
                    m = rec.metrics
                    row = {"timesteps": self.num_timesteps, "wall_time": round(time.perf_counter() - self.t0, 2),
                           "scenario": name, "seed": seed,
                           **{k: m.get(k, math.nan) if k != "terminated" else int(m.get(k, 0)) for k in METRIC_COLUMNS}}
                    self._write(row)
                    per_seed.append(row)
                for key in METRIC_COLUMNS:
                    vals = [float(r[key]) for r in per_seed]
                    self.logger.record(f"eval/{name}/{key}", float(np.nanmean(vals)) if not all(map(math.isnan, vals)) else math.nan)
                for r in per_seed:
                    value = float(r[metric])
                    eligible &= not r["terminated"] and math.isfinite(value)
                    if ev["max_hf_share"] is not None:
                        eligible &= max(float(r["hf_power_share_1"]), float(r["hf_power_share_2"])) <= ev["max_hf_share"]
                    ratio = ev["max_chattering_ratio"]
                    if ratio is not None:  # no more chattering than the reference agent on the same episode
                        ref = self.reference.get(name, {}).get(r["seed"])
                        if ref is None:
                            eligible = False
                        else:
                            for key in ("torque_tv_rate_1", "torque_tv_rate_2", "hf_power_share_1", "hf_power_share_2"):
                                eligible &= float(r[key]) <= ratio * float(ref[key])
                    scores.append(value)
            # the best model: lowest mean metric over every eval episode, among evaluations where no
            # episode terminated or chattered (HF power share above eval.max_hf_share, or TV rate / HF
            # share above eval.max_chattering_ratio times the reference agent's on the same episode)
            score = float(np.mean(scores)) if eligible and scores else math.inf
            self.logger.record("eval/score", score)
            if score < self.best:
                self.best, self.best_step = score, self.num_timesteps
                save_agent(self.out / "best", self.model, self.model.get_vec_normalize_env(), meta)
            self.logger.record("eval/best_" + self.cfg.eval["best_metric"], self.best)

        def _write(self, row: dict) -> None:
            new = not self.rows
            self.rows.append(row)
            with open(self.csv_path, "w" if new else "a", newline="") as fh:
                writer = csv.DictWriter(fh, fieldnames=list(row))
                if new:
                    writer.writeheader()
                writer.writerow(row)

    class CheckpointFolders(BaseCallback):
        """Every ``freq`` timesteps a loadable agent folder ``checkpoints/<timesteps>/``."""

        def __init__(self, freq: int, out: Path, meta_fn):
            super().__init__()
            self.freq, self.out, self.meta_fn, self.last = freq, out, meta_fn, 0

        def _on_step(self) -> bool:
            if self.num_timesteps - self.last >= self.freq:
                self.last = self.num_timesteps
                save_agent(self.out / "checkpoints" / f"{self.num_timesteps:09d}", self.model,
                           self.model.get_vec_normalize_env(), self.meta_fn(self.num_timesteps))
            return True

    return EvalMetricsCallback, CheckpointFolders


# ----------------------------------------------------------------------------------------- training
def _default_out(algo: str) -> Path:
    return model_dir(algo)


def train_from_config(algo: str, config_path: str | Path, out: str | Path | None = None,
                      timesteps: int | None = None, seed: int | None = None, progress_bar: bool = True) -> dict:
    """Train ``algo`` (``"ppo"`` or ``"ppo-residual"``) from the YAML at ``config_path`` into ``out``.

    Returns the ``train_info.json`` dict (wall time, timesteps, best evaluation, ...).
    """
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import CallbackList
    from stable_baselines3.common.utils import set_random_seed

    cfg = load_config(algo, config_path)
    if timesteps is not None:
        cfg.n_timesteps = _int(timesteps, "timesteps")
    if seed is not None:
        cfg.seed = _int(seed, "seed", minimum=0)
    out = Path(out) if out is not None else _default_out(algo)
    out.mkdir(parents=True, exist_ok=True)
    for stale in ("eval.csv", "learning_curve.png", "train_info.json"):
        (out / stale).unlink(missing_ok=True)
    for stale in ("best", "final", "checkpoints"):
        shutil.rmtree(out / stale, ignore_errors=True)
    torch.set_num_threads(1)
    set_random_seed(cfg.seed)
    t0 = time.perf_counter()
    venv = make_training_env(cfg)
    scaler = cfg.scaler()
    probe = gym.make(ENV_ID, scenario=cfg.scenario, backend=cfg.backend, **cfg.env_kwargs)
    torque_limit = probe.unwrapped.torque_limit
    policy_kwargs = dict(cfg.policy_kwargs)
    model = PPO(cfg.policy, venv, policy_kwargs=policy_kwargs or None, seed=cfg.seed, verbose=0,
                tensorboard_log=str(out / "tb"), **cfg.ppo_kwargs)
    if cfg.residual is not None and cfg.residual["zero_init"]:
        with torch.no_grad():  # the initial policy's mean is exactly the fuzzy SMC
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()
    meta_fn = lambda n: _meta(cfg, scaler, torque_limit, n)  # noqa: E731
    EvalMetricsCallback, CheckpointFolders = _callback_class()
    reference = reference_metrics(cfg)
    eval_cb = EvalMetricsCallback(cfg, out, meta_fn, t0, reference)
    callbacks = [eval_cb]
    if cfg.checkpoint_freq:
        callbacks.append(CheckpointFolders(cfg.checkpoint_freq, out, meta_fn))
    resolved = {**cfg.raw, "seed": cfg.seed, "n_timesteps": cfg.n_timesteps}
    (out / "config.yaml").write_text(f"# resolved from {cfg.source} for algo {algo}\n"
                                     + yaml.safe_dump(resolved, sort_keys=False))
    t_learn = time.perf_counter()
    model.learn(total_timesteps=cfg.n_timesteps, callback=CallbackList(callbacks), progress_bar=progress_bar,
                tb_log_name=algo)
    learn_seconds = time.perf_counter() - t_learn
    vecnorm = model.get_vec_normalize_env()
    save_agent(out / "final", model, vecnorm, meta_fn(model.num_timesteps))
    keep = cfg.eval["keep"] if eval_cb.best_step is not None else "final"
    src = out / ("best" if keep == "best" else "final")
    for name in (MODEL_FILE, VECNORM_FILE, META_FILE):
        if (src / name).is_file():
            shutil.copy2(src / name, out / name)
    info = {"algo": algo, "config": cfg.source, "seed": cfg.seed, "n_envs": cfg.n_envs,
            "vec_env": getattr(venv, "kind", "?"), "timesteps": int(model.num_timesteps),
            "wall_seconds": round(time.perf_counter() - t0, 1), "learn_seconds": round(learn_seconds, 1),
            "steps_per_second": round(model.num_timesteps / max(learn_seconds, 1e-9), 1),
            "kept": keep, "kept_timesteps": eval_cb.best_step if keep == "best" else int(model.num_timesteps),
            f"best_mean_{cfg.eval['best_metric']}": eval_cb.best,
            "torch": torch.__version__, "torch_threads": torch.get_num_threads(),
            "reference": {k: v for k, v in reference.items() if k != "episodes"}}
    (out / "train_info.json").write_text(json.dumps(info, indent=2, default=json_default) + "\n")
    try:
        plot_learning_curve(out / "eval.csv", out / "learning_curve.png", title=f"{algo} ({cfg.source})",
                            reference=reference.get("metrics"))
    except ImportError:  # matplotlib is an optional extra
        pass
    venv.close()
    return info


def reference_metrics(cfg: TrainConfig, agent: str = "fsmc") -> dict:
    """The classical ``agent``'s metrics on the eval scenarios and seeds (the learning curve's dashed
    lines); ``{}`` when the agent cannot be built."""

    ev = cfg.eval
    overrides = {"horizon": ev["horizon"]} if ev.get("horizon") else {}
    out: dict = {}
    episodes: dict = {}
    try:
        for name in ev["scenarios"]:
            env = gym.make(ENV_ID, scenario=name, backend=cfg.backend, **overrides)
            controller = make_base_controller(env, agent)
            rows = {seed: run_episode(controller, env, seed=seed).metrics for seed in ev["seeds"][name]}
            episodes[name] = {seed: {k: float(m.get(k, math.nan)) for k in METRIC_COLUMNS} for seed, m in rows.items()}
            out[name] = {k: float(np.mean([r[k] for r in episodes[name].values()])) for k in METRIC_COLUMNS}
    except Exception as exc:  # the classical agents are optional for a pure PPO run
        if cfg.eval.get("max_chattering_ratio") is not None:
            raise ValueError(f"{cfg.source}: eval.max_chattering_ratio needs the reference agent {agent!r}: {exc}") from exc
        return {"agent": agent, "error": repr(exc)}
    return {"agent": agent, "metrics": out, "episodes": episodes}


def plot_learning_curve(csv_path: str | Path, png_path: str | Path, title: str = "",
                        reference: dict | None = None) -> None:
    """RMSE, max error and torque TV rate vs timesteps, one line per eval scenario (log y axes).

    ``reference`` maps scenario names to metric dicts (e.g. the fuzzy SMC's) drawn as dashed lines.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with open(csv_path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    panels = [("rmse", "RMSE [m]"), ("max_abs_error", "max |e| [m]"), ("torque_tv_rate_1", "torque TV rate joint 1 [N m/s]"),
              ("hf_power_share_1", "HF power share joint 1 (> 10 Hz)")]
    fig, axes = plt.subplots(1, len(panels), figsize=(3.8 * len(panels), 3.4))
    for scen in dict.fromkeys(r["scenario"] for r in rows):
        sub = [r for r in rows if r["scenario"] == scen]
        steps = sorted({int(r["timesteps"]) for r in sub})
        for ax, (key, label) in zip(axes, panels):
            ys = []
            for s in steps:
                vals = [float(r[key]) for r in sub if int(r["timesteps"]) == s and r[key] not in ("", "nan")]
                ys.append(float(np.mean(vals)) if vals else math.nan)
            line, = ax.plot(steps, ys, marker=".", label=scen)
            if reference and scen in reference and key in reference[scen]:
                ax.axhline(reference[scen][key], ls="--", color=line.get_color(), lw=1, label=f"fsmc ({scen})")
            if any(y > 0 for y in ys if math.isfinite(y)):
                ax.set_yscale("log")
            ax.set_xlabel("timesteps")
            ax.set_title(label, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    plt.close(fig)


def evaluation_table(models: dict[str, str | Path] | None = None, scenarios: dict[str, list[int]] | None = None,
                     reference: str = "fsmc") -> str:
    """A markdown table of the mean metrics (and the worst max error) of ``reference`` and each
    trained model folder over whole deterministic episodes, as in ``models/README.md``::

        python -c "from fsmc_gym.experiments.training import evaluation_table; print(evaluation_table())"

    ``models`` maps labels to model folders (default the shipped ``models/ppo`` and
    ``models/ppo_residual``); ``scenarios`` maps scenario names to seeds (default paper: [0],
    randomized: 0-9).
    """

    models = models or {"ppo": model_dir("ppo"), "ppo-residual": model_dir("ppo-residual")}
    scenarios = scenarios or {"paper": [0], "randomized": list(range(10))}
    cols = ["rmse", "max_abs_error", "torque_tv_rate_1", "torque_tv_rate_2", "hf_power_share_1", "hf_power_share_2"]
    lines = ["| agent | scenario | episodes | RMSE [um] | max err [um] (worst) | TV rate 1, 2 [N m/s] | "
             "HF share 1, 2 | terminated |", "|---|---|---|---|---|---|---|---|"]
    for scen, seeds in scenarios.items():
        env = gym.make(ENV_ID, scenario=scen)
        agents_ = {reference: make_base_controller(env, reference)}
        agents_.update({label: load_agent(env, path) for label, path in models.items() if Path(path).exists()})
        for label, agent in agents_.items():
            rows = [run_episode(agent, env, seed=s).metrics for s in seeds]
            m = {k: float(np.mean([r.get(k, math.nan) for r in rows])) for k in cols}
            worst = max(r.get("max_abs_error", math.nan) for r in rows)
            lines.append(f"| {label} | {scen} | {len(seeds)} | {1e6 * m['rmse']:.1f} | {1e6 * m['max_abs_error']:.1f} "
                         f"({1e6 * worst:.1f}) | {m['torque_tv_rate_1']:.2f}, {m['torque_tv_rate_2']:.2f} | "
                         f"{m['hf_power_share_1']:.5f}, {m['hf_power_share_2']:.5f} | "
                         f"{sum(bool(r['terminated']) for r in rows)} |")
    return "\n".join(lines)
