# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Reading the board from its JSON
#
# `fsmc-gym leaderboard --out DIR` writes `leaderboard.md` for people and `leaderboard.json` for
# programs. This notebook reads only the JSON: its stamp, the ranked table with its intervals, a
# Pareto plot per scenario, and the episode cells, from which it recomputes the ranking and its
# sensitivity to the chattering weight.
#
# `FSMC_LEADERBOARD` names the board's folder (default `out/leaderboard`, which `make run` writes).

# %%
import json
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

BOARD = Path(os.environ.get("FSMC_LEADERBOARD", Path.cwd().parent / "out" / "leaderboard"))
path = BOARD / "leaderboard.json"
if not path.is_file():
    raise FileNotFoundError(f"{path}: no board there; run `make run` (or `fsmc-gym leaderboard --quick --out DIR`) "
                            f"and set FSMC_LEADERBOARD=DIR")
board = json.loads(path.read_text())
print("top-level keys:", list(board))

# %% [markdown]
# ## The stamp: what produced this board
#
# The version, a hash of every config the run read, and the suite itself (`config`): its agents,
# scenarios, seeds, horizon and which held-out split it evaluated.

# %%
cfg = board["config"]
print(f"fsmc-gym {board['version']}, configs hash {board['config_hash']}")
print(f"split {cfg['split']!r}, quick {cfg['quick']}, horizon {cfg['horizon']} s, backend {cfg['backend']}")
print("scenarios:", ", ".join(cfg["scenarios"]))
print("agents:   ", ", ".join(cfg["agents"]))

# %% [markdown]
# ## The headline: the ranked table with its intervals
#
# `table` holds one row per (scenario, agent), and the rows of scenario `"all"`: the mean over the
# scenarios of each scenario's mean. Each metric `m` has its `m_ci`: the half-width of a 95 %
# interval (Student t over the episodes; 0 where a deterministic scenario ran one episode).

# %%
table = board["table"]
overall = sorted((row for row in table if row["scenario"] == "all"), key=lambda row: row["rank"])


def plus_minus(row: dict, key: str, scale: float = 1.0, digits: int = 4) -> str:
    return f"{row[key] * scale:.{digits}g} ± {row[key + '_ci'] * scale:.2g}"


lines = ["| rank | agent | score | RMSE [mm] | HF torque [N m] | terminated |", "|---|---|---|---|---|---|"]
lines += [f"| {row['rank']} | {row['agent']} | {plus_minus(row, 'score')} | {plus_minus(row, 'rmse', 1e3)} | "
          f"{plus_minus(row, 'hf_torque_rms')} | {row['terminated']} |" for row in overall]
display(Markdown("\n".join(lines)))

# %% [markdown]
# ## Tracking against chattering, per scenario (the Pareto view)
#
# The score weighs tracking against chattering with one weight; the Pareto view needs none. An agent
# is on the front of a scenario when no other agent has both a lower RMSE and a lower HF torque
# (`dominated_by` lists those that do).

# %%
scenarios = [s for s in cfg["scenarios"] if any(row["scenario"] == s for row in table)]
fig, axes = plt.subplots(1, len(scenarios), figsize=(5 * len(scenarios), 3.8), squeeze=False)
for ax, scenario in zip(axes[0], scenarios):
    for row in (r for r in table if r["scenario"] == scenario):
        front = not row["dominated_by"]
        ax.errorbar(max(row["hf_torque_rms"], 1e-12), row["rmse"] * 1e3, yerr=row["rmse_ci"] * 1e3,
                    fmt="o" if front else "x", color="C0" if front else "C3")
        ax.annotate(row["agent"], (max(row["hf_torque_rms"], 1e-12), row["rmse"] * 1e3), fontsize=8,
                    xytext=(4, 4), textcoords="offset points")
    ax.set(xscale="log", yscale="log", xlabel="HF torque [N m]", ylabel="RMSE [mm]", title=scenario)
fig.tight_layout()
plt.show()

# %% [markdown]
# ## The ranking, recomputed from the cells
#
# `cells` holds one row per episode (agent, scenario, seed) with the terms of its score:
# `score = tracking_weight * tracking_term - chattering_weight * chattering_term - penalty_term`.
# An agent's board score is the mean over the scenarios of its mean score over that scenario's seeds,
# every scenario weighted equally. Recomputing it from the cells gives the table's scores.

# %%
cells = board["cells"]


def board_scores(chattering_weight: float | None = None) -> dict[str, float]:
    """Each agent's board score; ``chattering_weight`` replaces the env's weight when given."""
    per_scenario: dict[tuple[str, str], list[float]] = {}
    for c in cells:
        w = c["chattering_weight"] if chattering_weight is None else chattering_weight
        score = c["tracking_weight"] * c["tracking_term"] - w * c["chattering_term"] - c["penalty_term"]
        per_scenario.setdefault((c["agent"], c["scenario"]), []).append(score)
    agents = sorted({agent for agent, _ in per_scenario})
    return {agent: float(np.mean([np.mean(v) for (a, _), v in per_scenario.items() if a == agent]))
            for agent in agents}


recomputed = board_scores()
for row in overall:
    print(f"{row['agent']:16s} table {row['score']:.6f}  recomputed {recomputed[row['agent']]:.6f}")
assert all(abs(recomputed[row["agent"]] - row["score"]) < 1e-9 for row in overall)

# %% [markdown]
# ## How much the ranking depends on the chattering weight
#
# The board's sensitivity line halves and doubles the chattering weight; here is the whole curve.
# Where two lines cross, the weight decides which of the two agents ranks higher: read the Pareto
# view beside the rank.

# %%
weights = np.geomspace(0.01, 10, 31)
curves = {agent: [] for agent in recomputed}
for w in weights:
    for agent, score in board_scores(w).items():
        curves[agent].append(score)
fig, ax = plt.subplots(figsize=(7, 4))
for agent, scores in curves.items():
    ax.plot(weights, scores, label=agent)
ax.axvline(cells[0]["chattering_weight"], color="k", ls=":", label="the env's weight")
ax.set(xscale="log", xlabel="chattering weight", ylabel="board score")
ax.legend(fontsize=8)
plt.show()
order = lambda scores: sorted(scores, key=lambda a: (-scores[a], a))  # noqa: E731  (ties by name, as the board)
print("ranking at the env's weight:", order(recomputed))
print("ranking at 10x that weight: ", order(board_scores(10 * cells[0]["chattering_weight"])))

# %% [markdown]
# ## Learned agents over their training seeds
#
# `learned_seeds` (present when the board ran a learned agent's seed models) reports each learned
# agent over its training seeds: the interquartile mean of the score and a bootstrap 95 % interval.

# %%
if board["learned_seeds"]:
    for entry in board["learned_seeds"]:
        print({k: v for k, v in entry.items() if not isinstance(v, (list, dict))})
else:
    print("this board ran no learned agent's seed models")
