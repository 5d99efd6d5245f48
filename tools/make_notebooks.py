"""Write the project's notebooks from the cells below (without outputs).

    python tools/make_notebooks.py                     # both
    python tools/make_notebooks.py leaderboard         # only notebooks/leaderboard.ipynb

Executing them (and storing outputs) is a separate step, e.g. ``jupyter nbconvert --execute --inplace``.
"""

import sys

import nbformat as nbf


def nb(cells):
    n = nbf.v4.new_notebook()
    n.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    n.cells = [nbf.v4.new_markdown_cell(c[1]) if c[0] == "md" else nbf.v4.new_code_cell(c[1]) for c in cells]
    return n

repro = nb([
("md", """# The paper's three simulation steps, reproduced

*A New Robust Fuzzy Sliding Mode Control of Robot Manipulator in the Task Space in Presence of
Uncertainties*, section 6, on fsmc-gym's paper scenario (`configs/scenarios/paper.yaml`; DESIGN.md
section 2): the true arm of Table 1, the nominal model of Table 1 in every controller, the
`4 sin t` N task-space disturbance, Table 2's gains, Table 3's boundary layers.

* step 1: classic sliding mode, eq. 19 (`smc`);
* step 2: boundary-layer sliding mode, eq. 34, with Table 3's three `phi` (`bl-smc-wide`, `-mid`, `-narrow`);
* step 3: the TSK fuzzy sliding mode, eq. 36-43 (`fsmc`);
* and `ctc`, the feedback linearization with `-A s` only, which shows what the switching term buys.

The paper gives no reference trajectory, initial state, integrator, step or actuator limits
(DESIGN E8). We track a 0.2 m circle at 1 rad/s from a 1 cm offset, RK4 at 1 ms, so the absolute
figures cannot match the paper's; the orderings and magnitudes can be compared.
The same run is `fsmc-gym reproduce --out DIR`."""),
("code", """import os
from pathlib import Path
from IPython.display import Image, Markdown, display
from fsmc_gym.experiments.reproduction import run, figures, table, stability_table

HORIZON = float(os.environ.get("FSMC_NOTEBOOK_HORIZON", "10.0"))   # the tests run a shorter episode
OUT = Path(os.environ.get("FSMC_NOTEBOOK_OUT", "../out/reproduction"))
rows = run(HORIZON)
paths = figures(rows, OUT)
display(Markdown(table(rows)))"""),
("md", "## Desired and actual paths (the paper's Fig. 4)"),
("code", "display(Image(str(OUT / 'path.png')))"),
("md", "## Tracking error per axis (Figs. 5, 7, 10)"),
("code", "display(Image(str(OUT / 'errors.png')))"),
("md", "## Joint torques, with a 50 ms window that shows chattering (Figs. 6, 8, 9, 11)"),
("code", "display(Image(str(OUT / 'torques.png')))"),
("md", "## Torque spectra"),
("code", "display(Image(str(OUT / 'spectra.png')))"),
("md", """## Chattering in N m

`hf_torque_rms_j` (`fsmc_gym.chattering.high_frequency_rms`) is the RMS of joint `j`'s torque content
above the cut-off (10 Hz), from a detrended, `Hann^3`-windowed periodogram over the metric window.
Unlike the HF power share (a ratio to the task's own slow torque) and the TV rate (which, without
noise, measures the reference torque's own change), it is the chatter itself in N m. On the paper
scenario the smooth controllers now read apart (the old measures agree to four digits):"""),
("code", """import gymnasium as gym
import agents
from fsmc_gym.evaluation import run_episode
from fsmc_gym.scenario import load_scenario
from fsmc_gym.tables import Column, rows_table

paper = load_scenario("paper", horizon=HORIZON)
env = gym.make("TaskSpaceTwoLink-v0", scenario=paper)
smooth = [{"agent": r["controller"], **r} for r in rows if r["controller"] in ("ctc", "bl-smc-wide", "bl-smc-mid", "fsmc")]
for name in ("ppo", "ppo-residual"):
    smooth.append({"agent": name, **run_episode(agents.make(name, env), env, seed=0).metrics})
cols = [Column("agent"), *(Column(k, k, digits=4) for k in ("hf_torque_rms_1", "hf_torque_rms_2", "torque_tv_rate_1",
                                                             "hf_power_share_1"))]
display(Markdown(rows_table(smooth, cols)))"""),
("md", """Under measurement noise the measure follows the HF torque's actual amplitude. Below, the
`measurement_noise` scenario's sensor noise is scaled by 1/4, 1 and 4 for `fsmc` and `bl-smc-mid`;
the independent estimate is the RMS of `u - low(u)` with `low` a zero-phase double moving average
over `1/f_c` (edges dropped), a different filter with no window or periodogram. The HF share
saturates towards 1 and stops telling the amplitudes apart; the N m measure grows with the noise."""),
("code", """import dataclasses
import numpy as np
import matplotlib.pyplot as plt
from fsmc_gym.metrics import settle_window

def moving_average_hf_rms(u, dt, fc=10.0):
    w = int(round(1 / (fc * dt)))
    box = np.ones(w) / w
    low = np.convolve(np.convolve(u, box, "same"), box, "same")
    return float(np.sqrt(np.mean((u - low)[2 * w:-2 * w] ** 2)))

noisy = load_scenario("measurement_noise", horizon=HORIZON)
sweep, traces = [], {}
for scale in (0.25, 1.0, 4.0):
    sensors = {k: v * scale if isinstance(v, float) else v for k, v in dataclasses.asdict(noisy.sensors).items()}
    sc = load_scenario("measurement_noise", horizon=HORIZON, sensors=sensors)
    env = gym.make("TaskSpaceTwoLink-v0", scenario=sc)
    for name in ("fsmc", "bl-smc-mid"):
        rec = run_episode(agents.make(name, env), env, seed=2000)
        w = settle_window(rec.t, sc.settle_time)
        sweep.append({"agent": name, "noise x": scale, "hf_torque_rms_1": rec.metrics["hf_torque_rms_1"],
                      "moving-average HF RMS u1": moving_average_hf_rms(rec.torque[w, 0], sc.control_period),
                      "hf_power_share_1": rec.metrics["hf_power_share_1"]})
        if name == "fsmc":
            traces[scale] = (rec.t[w], rec.torque[w, 0], sc.control_period)
display(Markdown(rows_table(sweep, [Column("agent"), Column("noise x"), *(Column(k, k, digits=4) for k in (
    "hf_torque_rms_1", "moving-average HF RMS u1", "hf_power_share_1"))])))

fig, (ax_t, ax_f) = plt.subplots(1, 2, figsize=(13, 4))
for scale, (t, u, dt) in traces.items():
    part = (t >= t[0] + 1.0) & (t < t[0] + 1.2)
    ax_t.plot(t[part], u[part], lw=0.7, label=f"noise x{scale:g}")
    x = (u - u.mean()) * np.hanning(u.size) ** 3
    f = np.fft.rfftfreq(u.size, dt)
    ax_f.loglog(f[1:], np.abs(np.fft.rfft(x))[1:] / u.size, lw=0.5, label=f"noise x{scale:g}")
ax_f.axvline(10.0, color="k", ls="--", lw=0.8, label="cut-off 10 Hz")
ax_t.set(xlabel="t [s]", ylabel="u1 [N m]", title="fsmc under measurement noise: torque (200 ms)")
ax_f.set(xlabel="frequency [Hz]", ylabel="|U1| (Hann^3, normalized)", title="its spectrum")
for ax in (ax_t, ax_f):
    ax.legend(fontsize=8); ax.grid(True, which="both", alpha=0.3)
fig.tight_layout(); fig.savefig(OUT / "chattering_noise.png", dpi=100); plt.show()"""),
("md", """## The paper's claims, checked on this run

Each line is computed from the table above, not written by hand."""),
("code", """by = {r["controller"]: r for r in rows}
hf = lambda n: max(by[n]["hf_power_share_1"], by[n]["hf_power_share_2"])
claims = {
    "SMC's torques chatter (most power above 10 Hz)": hf("smc") > 0.5,
    "BL-SMC with the widest phi does not chatter": hf("bl-smc-wide") < 0.5,
    "BL-SMC with the narrowest phi chatters": hf("bl-smc-narrow") > 0.5,
    "the fuzzy SMC does not chatter": hf("fsmc") < 0.5,
    "among smooth BL-SMCs, the wider phi tracks worse (RMSE)": by["bl-smc-wide"]["rmse"] > by["bl-smc-mid"]["rmse"],
    "the fuzzy SMC tracks better than every smooth BL-SMC (RMSE)":
        all(by["fsmc"]["rmse"] < by[n]["rmse"] for n in ("bl-smc-wide", "bl-smc-mid", "bl-smc-narrow") if hf(n) < 0.5),
    "the fuzzy SMC tracks better than classic SMC (RMSE)": by["fsmc"]["rmse"] < by["smc"]["rmse"],
    "the switching term helps: every SMC variant tracks better than ctc": all(
        by[n]["rmse"] < by["ctc"]["rmse"] for n in by if n != "ctc"),
}
display(Markdown("\\n".join(f"* {'**holds**' if ok else '**does not hold**'}: {c}" for c, ok in claims.items())))"""),
("md", """## Discussion

**What reproduces.** Classic SMC (step 1) and the narrowest boundary layer (Table 3, setting 3)
chatter: almost all of their torque power lies above 10 Hz, with a band of several hundred N m on
joint 1, the magnitude the paper reports (225-700 N m). The wide boundary layer and the fuzzy SMC
give smooth torques. The switching term pays: every sliding-mode variant tracks better than the
feedback linearization with `-A s` alone.

**What does not.** In our simulation the fuzzy SMC does *not* track better than the best smooth
boundary layer: `bl-smc-mid` (phi = 0.15, 0.05) has a smaller RMSE and smaller maximum errors than
`fsmc`, and its torques are as smooth at our 1 ms step (the paper reports a 98-160 N m chattering
band for it; we see none). The reason is in DESIGN erratum E4: with the paper's rules the fuzzy
system's output is `F_hat - A s - K phi(s)` with `phi(s) = 2s/gamma - s|s|/gamma^2` inside
`|s| <= gamma`, a smooth saturation of slope `2/gamma = 4` at `s = 0`; a boundary layer `sat(s/phi)`
has slope `1/phi`, which is 6.7 and 20 for the middle setting. Near the sliding surface, where the
errors live, the fuzzy SMC *is* a boundary-layer SMC with `phi = gamma/2 = 0.25` on both axes, so
its tracking falls between the wide and the middle settings, as the table shows. The paper's
claim that the fuzzy SMC beats every boundary layer on both tracking and chattering does not hold
here.

**Magnitudes.** The paper reports errors of tens of micrometres on X and hundreds on Y; we see
tens to hundreds of micrometres on both axes. The paper's reference and step are unknown (E8);
ours, with its 1 cm initial offset and the nominal-model mismatch of Table 1, leaves an
uncertainty `|df|` of up to ~14 N (oracle table below) that the smooth laws only attenuate, by
about `|df| / (A + K slope)` in `s` and a further `1/lam` in `e`.

**The paper's own stability conditions.** With the true model known (an oracle analysis, E9),
`K_i > |df_i|` (eq. 32, 56) holds at every step with a wide margin, and `A_ii > |D_ii|/2`
(eq. 33, 57) holds too. The paper's derivation leaves out that `u = J_hat^T F` uses the nominal
Jacobian; `df_total` below includes that mismatch, and stays below `K` as well."""),
("code", "display(Markdown(stability_table(rows)))"),
])

lb = nb([
("md", """# The fsmc-gym leaderboard

Loads the leaderboard's JSON (written by `fsmc-gym leaderboard --out DIR`, or `make run`) and shows
the ranked tables and the plots. Set `FSMC_LEADERBOARD` to another folder to read another run."""),
("code", """import json, os
from pathlib import Path
from IPython.display import Image, Markdown, display

from fsmc_gym.metrics import METRICS

OUT = Path(os.environ.get("FSMC_LEADERBOARD", "../out/leaderboard"))
data = json.loads((OUT / "leaderboard.json").read_text())
print(f"fsmc-gym {data['version']}, configs hash {data['config_hash']}, {len(data['cells'])} cells")
display(Markdown((OUT / "leaderboard.md").read_text()))"""),
("code", """rmse, hf = METRICS["rmse"], METRICS["hf_torque_rms"]  # the metric registry: unit, display scale, label
print(f"split: {data['config'].get('split')}")
best = [e for e in data["table"] if e["scenario"] == "all"]
for e in best:
    print(f"{e['rank']:>2} {e['agent']:<15} score {e['score']:.4f}   {rmse.label} {e['rmse'] * rmse.scale():8.4f} "
          f"{rmse.display_unit}   {hf.label} {e['hf_torque_rms']:.3g} {hf.unit}   Pareto front in "
          f"{len(e['pareto_in'])}/{e['scenarios']} scenarios")"""),
("md", """## Ranking rule

The ranking sentence, what the intervals mean and the rank against the chattering weight, as printed on the board:"""),
("code", """md = (OUT / "leaderboard.md").read_text().splitlines()
display(Markdown("\\n\\n".join(l for l in md if l.startswith(("Ranking:", "Intervals", "Rank against", "**Split")))))"""),
("md", "## Pareto fronts: tracking error against the chattering measure, per scenario"),
("code", """for png in sorted(OUT.glob("pareto_*.png")):
    display(Image(str(png)))"""),
("md", "## Tracking error against chattering (means over scenarios)"),
("code", "display(Image(str(OUT / 'error_vs_chattering.png')))"),
("md", "## Error and torque traces per agent"),
("code", """for png in sorted(OUT.glob("traces_*.png")):
    display(Markdown(f"### {png.stem.removeprefix('traces_')}"))
    display(Image(str(png)))"""),
])
NOTEBOOKS = {"paper_reproduction": repro, "leaderboard": lb}

if __name__ == "__main__":
    for name in sys.argv[1:] or NOTEBOOKS:
        if name not in NOTEBOOKS:
            sys.exit(f"make_notebooks: no notebook {name!r}; known: {sorted(NOTEBOOKS)}")
        nbf.write(NOTEBOOKS[name], f"notebooks/{name}.ipynb")
