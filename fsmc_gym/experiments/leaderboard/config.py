"""The leaderboard suite (``configs/leaderboard.yaml``): a typed, frozen, validated config.

======================  ==========================================================================
key                     meaning
======================  ==========================================================================
``agents``              registered agent names (``agents.available()``: gain files, learned agents, entry
                        points of the group ``fsmc_gym.agents``) or import specs ``mypkg.mymodule:MyAgent``
                        of agents from outside the package (docs/own-agent.md), a non-empty list
``splits``              the held-out protocol: ``training``, ``validation`` and ``test``, each a mapping
                        ``{scenarios: [...], seeds: [first, last]}`` (an inclusive seed range); the
                        three ranges must be disjoint. The board evaluates one split (``test`` by
                        default; ``fsmc-gym leaderboard --split validation`` for selection and tuning):
                        its scenarios, with the first ``episodes`` seeds of its range
``episodes``            seeds per stochastic scenario, the first of the split's range (default 5)
``scenarios``/``seeds`` instead of ``splits``: an ad-hoc suite (split ``custom``): scenario names or
                        files and non-negative seeds, non-empty lists (a deterministic scenario runs the
                        first seed)
``backend``             ``analytic`` (default) or ``pymunk``
``horizon``             episode length [s] for every scenario, or ``null`` for each scenario's own
``cutoff_hz``           the cut-off of the chattering measure and of the HF power share [Hz] (default 10)
``chattering_weight``   the score's weight ``w`` [decades of tracking error per torque limit of HF torque]
                        (:mod:`.score`; default 10: 10 % of the torque limit costs one decade), >= 0
``dac_bits``            the resolution floor of the chattering measure: one step of a DAC of this many
                        bits over ``[-u_max, u_max]`` (default 16: 0.046 N m at 1500 N m), 1 to 64
``chatter_share``       display only: the ``HF share`` flag column marks a joint share above this, in
                        (0, 1] (default 0.5); it decides no rank
``cell_timeout``        the most wall-clock seconds a cell may take (default 600), or ``null`` for no limit; a
                        scenario's cells run at once in one vector env (:mod:`.jobs`), so on the analytic
                        backend they share it, on pymunk (a cell after the other) each has its own. A
                        job past it is stopped, its processes killed, and the board ends naming the
                        scenario and the agent that was running
``ablations``           ``{agent: the agent it ablates}``: agents run on every episode but not ranked,
                        each reported beside its reference (:mod:`.ablations`)
``sensing``             the test scenarios that sense as hardware does (a measurement delay, velocities by
                        a filtered difference): the board says which agents keep their rank with them
                        (:mod:`.sensing`); another split or a quick run keeps those it has
``classes``             ``{class: [scenario, ...]}``: the test scenarios grouped by what they vary, each
                        class's Pareto front of tracking against chattering reported (:mod:`.classes`)
``quick``               a mapping of ``horizon``, ``episodes``, ``seeds``, ``scenarios``, ``agents`` that
                        ``fsmc-gym leaderboard --quick`` lays over the keys above (with splits, its
                        ``scenarios`` are a subset of the test split; ``--quick --split validation``
                        runs the validation split's own)
======================  ==========================================================================

Beside the file, :func:`load_config` takes ``extra_agents`` (added to the board's agents:
``fsmc-gym leaderboard --agent SPEC``) and ``agent_gains`` (``{agent: gains YAML}``: ``--agent-gains``),
the keyword arguments the agent is built with (``agents.make(agent, env, **gains)``).

Every bad value raises :class:`LeaderboardError` naming the file and the key, through the shared
checkers of :mod:`fsmc_gym.util.config`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import gymnasium as gym

from fsmc_gym import agents
from fsmc_gym.util.config import At, ConfigError, check_fields, check_instance, checked, choice, integer, mapping, \
    name, name_list, nonnegative, optional, positive, read_yaml, real
from fsmc_gym.experiments.leaderboard.score import CHATTERING_WEIGHT, DAC_BITS
from fsmc_gym.evaluation.metrics import require_metric_window
from fsmc_gym.util.resources import LEADERBOARD_CONFIG
from fsmc_gym.sim.scenario import Scenario, load_scenario
from fsmc_gym.evaluation.splits import SPLITS, Split, parse_splits

__all__ = ["CELL_TIMEOUT", "DEFAULT_CONFIG", "SPLITS", "LeaderboardConfig", "LeaderboardError", "Split", "load_config", "load_splits"]

DEFAULT_CONFIG = LEADERBOARD_CONFIG
QUICK_KEYS = ("horizon", "seeds", "episodes", "scenarios", "agents")
YAML_KEYS = ("agents", "splits", "episodes", "scenarios", "seeds", "backend", "horizon", "cutoff_hz",
             "chattering_weight", "dac_bits", "chatter_share", "cell_timeout", "ablations", "sensing", "classes", "quick")
CELL_TIMEOUT = 600.0
"""Seconds a cell may take by default (the full board's longest job, all of a scenario's cells, takes
well under a minute on the reference machine)."""


class LeaderboardError(ConfigError):
    """A bad leaderboard config or run: the message names the file or folder and the key."""


def _seeds(value: Any, at: At) -> tuple[int, ...]:
    """A non-empty list of non-negative integers."""
    if not isinstance(value, (list, tuple)) or not value:
        at.fail("must be a non-empty list of seeds (integers >= 0)", value)
    check = integer(0)
    return tuple(check(s, at / i) for i, s in enumerate(value))


def _ablations(value: Any, at: At) -> dict[str, str]:
    """``{ablation: reference}``: agents the board runs but does not rank, each beside the agent it
    ablates (:mod:`.ablations`)."""
    pairs = mapping()(value or {}, at)
    check = name()
    return {check(a, at): check(ref, at / a) for a, ref in pairs.items()}


def _sensing(value: Any, at: At) -> tuple[str, ...]:
    """The scenarios that sense as hardware does (:mod:`.sensing`): a list of names, or none."""
    return name_list(value, at) if value else ()


def _classes(value: Any, at: At) -> dict[str, tuple[str, ...]]:
    """``{class: [scenario, ...]}``: the scenario classes of the Pareto verdict (:mod:`.classes`), or none."""
    groups = mapping()(value or {}, at)
    check = name()
    return {check(c, at): name_list(members, at / c) for c, members in groups.items()}


def _agent_gains(value: Any, at: At) -> dict[str, dict[str, Any]]:
    """``{agent: {keyword: value}}``: the keywords each named agent is built with."""
    gains = mapping()(value, at)
    return {agent: mapping()(kw, at / agent) for agent, kw in gains.items()}


@dataclass(frozen=True)
class LeaderboardConfig:
    """The suite: every agent times every scenario times the seeds (module docstring's table)."""

    agents: tuple[str, ...] = field(metadata=checked(name_list))
    scenarios: tuple[str, ...] = field(metadata=checked(name_list))
    seeds: tuple[int, ...] = field(default=(0,), metadata=checked(_seeds))
    backend: str = field(default="analytic", metadata=checked(choice(("analytic", "pymunk"))))
    horizon: float | None = field(default=None, metadata=checked(optional(positive())))
    cutoff_hz: float = field(default=10.0, metadata=checked(positive()))
    chattering_weight: float = field(default=CHATTERING_WEIGHT, metadata=checked(nonnegative()))
    dac_bits: int = field(default=DAC_BITS, metadata=checked(integer(1, 64)))
    chatter_share: float = field(default=0.5, metadata=checked(real(0.0, 1.0, low_open=True)))
    cell_timeout: float | None = field(default=CELL_TIMEOUT, metadata=checked(optional(positive())))
    agent_gains: dict[str, dict[str, Any]] = field(default_factory=dict, metadata=checked(_agent_gains))
    ablations: dict[str, str] = field(default_factory=dict, metadata=checked(_ablations))
    sensing: tuple[str, ...] = field(default=(), metadata=checked(_sensing))
    classes: dict[str, tuple[str, ...]] = field(default_factory=dict, metadata=checked(_classes))
    source: str = "<config>"
    quick: bool = False
    split: str = "custom"

    def __post_init__(self) -> None:  # a config built directly is checked (and its lists made tuples) too
        at = At(self.source, error=LeaderboardError)
        check_instance(self, at)
        for ablation, reference in self.ablations.items():
            if reference in self.ablations or reference == ablation:
                (at / "ablations" / ablation).fail("must name a ranked agent as its reference", reference)

    @property
    def ranked_agents(self) -> tuple[str, ...]:
        """The agents the board ranks: its agents but the ablations."""
        return tuple(a for a in self.agents if a not in self.ablations)

    def make_agent(self, name: str, env: Any) -> Any:
        """``agents.make(name, env, **gains)`` with the board's gains for ``name`` (none for most)."""
        return agents.make(name, env, **self.agent_gains.get(name, {}))

    def scenario(self, name: str) -> Scenario:
        """The scenario ``name`` with the suite's horizon laid over it (when one is set)."""
        return load_scenario(name, **({"horizon": self.horizon} if self.horizon else {}))

    def as_dict(self) -> dict:
        """The config as plain JSON data (lists for tuples), as ``leaderboard.json`` stores it."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(self).items()}


def _read(path: str | Path) -> tuple[dict, At]:
    path = Path(path)
    at = At(str(path), error=LeaderboardError)
    if not path.is_file():
        raise LeaderboardError(f"leaderboard config {str(path)!r} does not exist")
    data = read_yaml(path, LeaderboardError, "leaderboard keys")
    mapping(YAML_KEYS)(data, at)
    return data, at


def load_splits(path: str | Path = DEFAULT_CONFIG) -> dict[str, Split]:
    """The held-out protocol of the config at ``path`` (:func:`fsmc_gym.evaluation.splits.load_splits`, with the
    whole file checked as a leaderboard config)."""
    data, at = _read(path)
    if "splits" not in data:
        (at / "splits").fail("is required here (the training, validation and test splits)")
    return parse_splits(data["splits"], at / "splits")


def _read_gains(agent: str, path: str | Path) -> dict[str, Any]:
    """The keyword arguments of ``agent`` from the YAML mapping at ``path`` (``--agent-gains``)."""
    path = Path(path)
    if not path.is_file():
        raise LeaderboardError(f"--agent-gains {str(path)!r} (for agent {agent!r}): the file does not exist")
    data = read_yaml(path, LeaderboardError, "gains")
    return mapping()(data, At(f"--agent-gains {str(path)!r}", error=LeaderboardError))


def load_config(path: str | Path, quick: bool = False, split: str = "test", extra_agents: Sequence[str] = (),
                agent_gains: Mapping[str, str | Path] | None = None) -> LeaderboardConfig:
    """The leaderboard config at ``path``, validated, with its ``quick`` section laid over it if asked.

    With ``splits``, the board's scenarios and seeds are those of ``split`` (``test`` by default;
    ``validation`` for selection and tuning code); ``training`` is refused (not a board).
    ``extra_agents`` join the board's agents; ``agent_gains`` maps an agent to its gains YAML."""
    path = Path(path)
    data, at = _read(path)
    quick_part = mapping(QUICK_KEYS)(data.pop("quick", None) or {}, at / "quick")
    if quick:
        data.update(quick_part)
    listed_in_file = list(data.get("agents") or []) if isinstance(data.get("agents"), list) else []
    if extra_agents:
        listed = list(data.get("agents") or [])
        data["agents"] = listed + [a for a in dict.fromkeys(extra_agents) if a not in listed]
    data["agent_gains"] = {agent: _read_gains(agent, file) for agent, file in (agent_gains or {}).items()}
    split_name = "custom"
    if "splits" in data:
        splits = parse_splits(data.pop("splits"), at / "splits")
        if split not in ("validation", "test"):
            raise LeaderboardError(f"{path}: split {split!r}: the board evaluates the validation or the test split")
        for key in ("scenarios", "seeds"):
            if key in data and not (quick and key in quick_part):
                (at / key).fail(f"comes from splits.{split} in a config with splits; remove it")
        chosen = splits[split]
        if quick and "scenarios" in quick_part and split != "test":
            del data["scenarios"]  # quick.scenarios pick from the test split; another split runs its own
        episodes = integer(1)(data.pop("episodes", 5), at / "episodes")
        data.setdefault("scenarios", list(chosen.scenarios))
        data["seeds"] = list(chosen.seeds(episodes))
        split_name = split
        for i, name in enumerate(data["scenarios"]):
            if name not in chosen.scenarios:
                (at / "quick" / "scenarios" / i).fail(f"is not a scenario of splits.{split}", name)
    else:
        for key in ("episodes",):
            if key in data:
                (at / key).fail("needs splits (an ad-hoc config lists its seeds)")
        if split != "test":
            raise LeaderboardError(f"{path}: --split {split}: this config declares no splits")
    for key in ("agents", "scenarios"):
        if key not in data:
            (at / key).fail("is required (a non-empty list of names)")
    if split_name != "test" or quick:  # another split or a quick run keeps the ones it has
        listed = data.get("scenarios")  # checked below: only its names count here
        have = {s for s in listed if isinstance(s, str)} if isinstance(listed, (list, tuple)) else set()
        if isinstance(data.get("sensing"), list):
            data["sensing"] = [s for s in data["sensing"] if s in have]
        if isinstance(data.get("classes"), dict):
            kept = {c: [s for s in m if s in have] for c, m in data["classes"].items() if isinstance(m, list)}
            data["classes"] = {c: m for c, m in kept.items() if m}
    cfg = check_fields(LeaderboardConfig, {**data, "source": str(path), "quick": bool(quick), "split": split_name}, at)
    if not (quick and "agents" in quick_part):  # a quick run's own agents may leave an ablation out
        for ablation, reference in cfg.ablations.items():
            if ablation not in cfg.agents or reference not in cfg.agents:
                (at / "ablations" / ablation).fail(f"names an agent the board does not run (its agents: "
                                                   f"{list(cfg.agents)})", f"{ablation}: {reference}")
    if split_name == "test" and not quick:
        named = [(at / "sensing" / i, s) for i, s in enumerate(cfg.sensing)]
        named += [(at / "classes" / c / i, s) for c, members in cfg.classes.items() for i, s in enumerate(members)]
        for where, scenario in named:
            if scenario not in cfg.scenarios:
                where.fail(f"is not a scenario of the board (its scenarios: {list(cfg.scenarios)})", scenario)
    unused = sorted(set(cfg.agent_gains) - set(cfg.agents))
    if unused:
        raise LeaderboardError(f"--agent-gains: {unused} are not agents of the board; its agents: {list(cfg.agents)}")
    for name in cfg.scenarios:
        try:
            sc = cfg.scenario(name)
        except ValueError as exc:
            raise LeaderboardError(f"{path}: scenarios: {exc}") from None
        try:
            require_metric_window(sc.horizon, sc.settle_time, f"scenario {name!r}")
        except ValueError as exc:
            raise LeaderboardError(f"{path}: horizon: {exc}") from None
    known = set(agents.available())
    given = [a for a in dict.fromkeys(extra_agents) if a not in listed_in_file]  # named by --agent, not the file
    for agent in cfg.agents:
        where = f"--agent {agent!r}" if agent in given else f"{path}: agents"
        try:
            outside = agents.is_outside(agent)
        except ValueError as exc:  # an import spec that does not import
            raise LeaderboardError(f"{where}: {exc}") from None
        if agent not in known and not outside:
            raise LeaderboardError(f"{where}: {agent!r} is not registered; available: {sorted(known)} "
                                   "(or an import spec mypkg.mymodule:MyAgent)")
    _check_gains(cfg, agent_gains or {})
    return cfg


def _check_gains(cfg: LeaderboardConfig, files: Mapping[str, str | Path]) -> None:
    """Build each agent that has board gains once, with them, on the first scenario: a bad gain is
    refused before anything is written (it was found in the first job, after the folder, its lock
    and an empty ``cells/`` were made), naming the gains file and the agent."""
    if not files:
        return
    env = gym.make("TaskSpaceTwoLink-v0", scenario=cfg.scenario(cfg.scenarios[0]), backend=cfg.backend)
    for agent, file in files.items():
        try:
            cfg.make_agent(agent, env)
        except Exception as exc:  # a user's class may raise anything on a bad keyword
            raise LeaderboardError(f"--agent-gains {str(file)!r} (for agent {agent!r}): {type(exc).__name__}: "
                                   f"{' '.join(str(exc).split())}") from None
    env.close()
