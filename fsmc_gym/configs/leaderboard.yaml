# The leaderboard suite: every agent times every scenario of one split times its seeds
# (deterministic scenarios run the first seed only: every seed gives the same episode).
agents: [ctc, ctc-tuned, smc, bl-smc-wide, bl-smc-mid, bl-smc-narrow, bl-smc-tuned, bl-smc-matched, fsmc, fsmc-tuned,
         fsmc-literal, sta-smc, sta-smc-tuned, ismc, ismc-tuned, pi-s, ppo, ppo-residual]
# *-tuned: gains tuned on the validation split (fsmc-gym tune); bl-smc-matched (phi = gamma / 2, the boundary layer
# fsmc reduces to) and pi-s (an untuned PI on s) are the matched baselines of issue 24 item 7
ablations:             # run on every episode, not ranked: each reported beside the agent it ablates (leaderboard/ablations.py)
  fsmc-literal: fsmc   # the paper's fuzzy rules read as printed (docs/design.md E4)
# The held-out protocol (docs/board.md): disjoint seed ranges, each split a list of scenarios.
# Learned agents train on `training` only; model selection, early stopping and tuning read `validation`
# only (agents/ppo's eval section names this split); the board reports `test` (nothing selects on it).
splits:
  training:
    scenarios: [training, training_hardware, training_friction, training_payload, training_lag]
    seeds: [0, 999]
  validation:   # never a test scenario (fsmc_gym/evaluation/splits.py): not `paper`; the val_* build on validation_hardware
    scenarios: [validation, randomized, val_step_disturbance, val_band_disturbance, val_circle_fast,
                val_near_singularity, val_control_period_2ms, val_stress, val_friction, val_payload]
    seeds: [1000, 1999]
  test:         # paper: the paper's clean case; every other one builds on hardware.yaml (noise, 3 ms lag)
    scenarios: [paper, circle_reverse, circle_fast, circle_offset, figure_eight, point_to_point,
                disturbance_shift, no_disturbance, heavy_disturbance, arm_beyond, control_period_2ms,
                heavy_noise, actuator_lag, step_disturbance, band_disturbance, near_singularity, stress,
                stiction, payload, torque_limited, measurement_delay, filtered_velocity]
    seeds: [2000, 2999]
classes:               # the Pareto verdict per class (leaderboard/classes.py); paper, the reproduction case, is in none
  reference: [circle_reverse, circle_fast, circle_offset, figure_eight, point_to_point, near_singularity]
  disturbance: [disturbance_shift, no_disturbance, heavy_disturbance, step_disturbance, band_disturbance]
  sensing: [heavy_noise, measurement_delay, filtered_velocity]
  drives: [control_period_2ms, actuator_lag, torque_limited, stiction]
  model: [arm_beyond, payload, stress]
sensing: [measurement_delay, filtered_velocity]   # sensing as hardware does: the board says who keeps its rank with them (leaderboard/sensing.py)
episodes: 5            # seeds per stochastic scenario: the first 5 of the split's range
backend: analytic
horizon: null          # each scenario's own (10 s)
cutoff_hz: 10.0        # the chattering measure (HF torque RMS) and the HF power share above this frequency
chattering_weight: 10.0  # the score: decades of tracking error per torque limit of HF torque (leaderboard/score.py)
dac_bits: 16           # resolution floor of the HF torque: one step of a 16-bit DAC over +-torque limit (0.046 N m)
chatter_share: 0.5     # display only: the HF-share flag column; it decides no rank
quick:                 # `fsmc-gym leaderboard --quick`
  horizon: 2.0          # 1 s metric window after the settle window: a smoke test of the pipeline
  episodes: 2
  scenarios: [paper, step_disturbance, stress]   # the clean case, a hardware case, the combined stress case
