# The leaderboard suite: every agent times every scenario of one split times its seeds
# (deterministic scenarios run the first seed only: every seed gives the same episode).
agents: [ctc, ctc-tuned, smc, bl-smc-wide, bl-smc-mid, bl-smc-narrow, bl-smc-tuned, fsmc, fsmc-tuned, sta-smc,
         sta-smc-tuned, ppo, ppo-residual]   # *-tuned: gains tuned on the validation split (fsmc-gym tune)
# The held-out protocol (notes: ISSUE10_SUITE.md): disjoint seed ranges, each split a list of scenarios.
# Learned agents train on `training` only; model selection, early stopping and tuning read `validation`
# only (agents/ppo's eval section names this split); the board reports `test` (nothing selects on it).
splits:
  training:
    scenarios: [training]
    seeds: [0, 999]
  validation:
    scenarios: [validation, randomized]   # never a test scenario (fsmc_gym/splits.py): not `paper`
    seeds: [1000, 1999]
  test:
    scenarios: [paper, circle_reverse, circle_fast, circle_offset, figure_eight, point_to_point,
                disturbance_shift, no_disturbance, heavy_disturbance, arm_beyond, control_period_2ms,
                measurement_noise, actuator_lag]
    seeds: [2000, 2999]
episodes: 5            # seeds per stochastic scenario: the first 5 of the split's range
backend: analytic
horizon: null          # each scenario's own (10 s)
cutoff_hz: 10.0        # the chattering measure (HF torque RMS) and the HF power share above this frequency
chatter_share: 0.5     # display only: the HF-share flag column; it decides no rank
quick:                 # `fsmc-gym leaderboard --quick`
  horizon: 2.0          # 1 s metric window after the settle window: a smoke test of the pipeline
  episodes: 2
  scenarios: [paper, circle_reverse, point_to_point, heavy_disturbance, arm_beyond, measurement_noise,
              actuator_lag]   # one per kind of shift (reference, disturbance, arm, sensors, actuators): 13 measured 63 s CPU
