# The leaderboard suite: every agent times every scenario times the seeds
# (deterministic scenarios run the first seed only: every seed gives the same episode).
agents: [ctc, smc, bl-smc-wide, bl-smc-mid, bl-smc-narrow, fsmc, ppo, ppo-residual]
scenarios: [paper, randomized, figure_eight, heavy_disturbance, measurement_noise]
seeds: [0, 1, 2, 3, 4]
backend: analytic
horizon: null          # each scenario's own (10 s)
cutoff_hz: 10.0        # high-frequency power share above this frequency
chatter_share: 0.5     # an agent chatters when a joint's HF share exceeds this
quick:                 # `fsmc-gym leaderboard --quick`
  horizon: 3.0
  seeds: [0, 1]
