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
# # The paper's three simulation steps, reproduced
#
# *A New Robust Fuzzy Sliding Mode Control of Robot Manipulator in the Task Space in Presence of
# Uncertainties*, section 6, on fsmc-gym's paper scenario (`fsmc_gym/configs/scenarios/paper.yaml`,
# [the design page](../docs/design.md), section 3): the true arm of Table 1, the nominal model of
# Table 1 in every controller, the `4 sin t` N task-space disturbance, Table 2's gains, Table 3's
# boundary layers.
#
# * step 1: classic sliding mode, eq. 19 (`smc`);
# * step 2: boundary-layer sliding mode, eq. 34, with Table 3's three `phi` (`bl-smc-wide`, `-mid`, `-narrow`);
# * step 3: the TSK fuzzy sliding mode, eq. 36-43 (`fsmc`);
# * and `ctc`, the feedback linearization with `-A s` only, which shows what the switching term buys.
#
# The paper gives no reference path, initial state, integrator, time step or actuator limits
# (erratum E8), so its absolute figures cannot be matched; its orderings and magnitudes can.
# The same run, with figures written to files, is `fsmc-gym reproduce --out DIR`.
# `FSMC_NOTEBOOK_HORIZON` shortens the episode (the paper's is 10 s; the tests run 1.5 s).

# %%
import os

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

from fsmc_gym.experiments.reproduction import run, stability_table, table

HORIZON = float(os.environ.get("FSMC_NOTEBOOK_HORIZON", "10.0"))
rows = run(HORIZON)  # the six controllers on the paper scenario, their runs kept
by_name = {row["controller"]: row for row in rows}
display(Markdown(table(rows)))

# %% [markdown]
# The table holds our figures after the 1 s settle window with the paper's in parentheses. *HF torque*
# is the chattering measure in N m: each joint torque's RMS above 10 Hz.

# %% [markdown]
# ## Desired and actual paths (the paper's Fig. 4)

# %%
fig, ax = plt.subplots(figsize=(5, 5))
first = rows[0]["run"].episode
ax.plot(first.x_ref[:, 0], first.x_ref[:, 1], "k--", lw=2, label="reference")
for row in rows:
    rec = row["run"].episode
    ax.plot(rec.x[:, 0], rec.x[:, 1], lw=1, label=row["controller"])
ax.set(xlabel="X [m]", ylabel="Y [m]", aspect="equal")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# ## Tracking error per axis (Figs. 5, 7, 10)

# %%
fig, axes = plt.subplots(1, 2, figsize=(12, 3.6), sharex=True)
for row in rows:
    rec = row["run"].episode
    for axis, ax in enumerate(axes):
        ax.plot(rec.t, rec.error[:, axis] * 1e6, lw=1, label=row["controller"])
for axis, ax in enumerate(axes):
    ax.set(xlabel="t [s]", ylabel=f"e_{'xy'[axis]} [µm]", ylim=(-1500, 1500))
axes[0].legend(fontsize=8)
plt.show()

# %% [markdown]
# ## Chattering: the torques in a 50 ms window (Figs. 6, 8, 9, 11)
#
# A discontinuous switching term (`smc`, and `bl-smc-narrow` whose layer is thinner than one
# control period's motion) makes the torque jump by hundreds of N m from one millisecond to the next;
# the wide boundary layer and the fuzzy SMC give a smooth torque.

# %%
fig, ax = plt.subplots(figsize=(10, 3.6))
for name in ("smc", "bl-smc-narrow", "bl-smc-wide", "fsmc"):
    rec = by_name[name]["run"].episode
    window = (rec.t >= HORIZON - 0.05)
    ax.plot(rec.t[window], rec.torque[window, 0], lw=1, label=name)
ax.set(xlabel="t [s]", ylabel="u1 [N m]")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# ## What holds, computed
#
# Each line is a claim of the paper checked on these runs (`hf_power_share_1`: the share of joint
# 1's torque power above 10 Hz).

# %%
share = {name: row["hf_power_share_1"] for name, row in by_name.items()}
rmse = {name: row["rmse"] for name, row in by_name.items()}
claims = {
    "smc chatters (HF share > 0.9)": share["smc"] > 0.9,
    "the narrowest boundary layer chatters": share["bl-smc-narrow"] > 0.9,
    "the wide boundary layer does not (HF share < 0.5)": share["bl-smc-wide"] < 0.5,
    "the fuzzy SMC does not": share["fsmc"] < 0.5,
    "a wider boundary layer tracks worse (RMSE wide > mid)": rmse["bl-smc-wide"] > rmse["bl-smc-mid"],
    "every sliding-mode variant beats ctc on RMSE": all(rmse[n] < rmse["ctc"] for n in rmse if n != "ctc"),
    "the fuzzy SMC tracks best (the paper's claim)": min(rmse, key=rmse.get) == "fsmc",
}
for claim, holds in claims.items():
    print(f"{'holds  ' if holds else 'fails  '} {claim}")

# %% [markdown]
# The last claim fails: with the paper's rules the fuzzy output is `F_hat - A s - K phi(s)` with `phi`
# a smooth saturation of slope `2 / gamma` at `s = 0` (erratum E4), so near the sliding surface the
# fuzzy SMC *is* a boundary layer of width `gamma / 2 = 0.25`, between the wide and the middle settings.

# %% [markdown]
# ## The stability conditions, checked along the runs (eq. 32-33, 56-57)
#
# An oracle analysis: with the true model known, the margins `K_i - |df_i|` and `A - |D| / 2` are
# computed at every step (erratum E9). Positive minima mean the paper's conditions held throughout.

# %%
display(Markdown(stability_table(rows)))
