# Residual PPO (`fsmc-gym train ppo-residual --config configs/agents/ppo_residual.yaml`): the fuzzy
# SMC's action plus a learned correction of at most `residual.fraction` (5 %) of the torque limit,
# a = clip(a_fsmc + 0.05 * a_ppo, -1, 1). The policy's last layer starts at zero, so the initial
# policy is exactly the fuzzy SMC; log_std_init = -3 keeps the exploration noise at ~4 N m.
TaskSpaceTwoLink-v0:
  n_envs: 8
  n_timesteps: 4.0e6            # ~15 min on this 2-core CPU (models/README.md)
  policy: MlpPolicy
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(log_std_init=-3, net_arch=[64, 64])"
  learning_rate: lin_3.0e-4
  n_steps: 512
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  seed: 0
  scenario: randomized          # the paper arm with masses +-20 %, lengths +-10 %, drawn per episode
  env_kwargs:                   # the full 10 s (1.6 laps of the circle); a wider torque-rate scale
    reward: {torque_rate_scale: 100.0}   # so the chattering term is not saturated by exploration noise
  residual: {fraction: 0.05, base: fsmc, zero_init: true}
  eval:
    freq: 100000
    split: validation           # held out: the leaderboard's validation split (configs/leaderboard.yaml)
    seeds: {paper: [1000], randomized: [1000, 1001, 1002]}   # validation seeds; paper is deterministic
    best_metric: max_abs_error
    max_chattering_ratio: 1.01  # keep only models with TV rate and HF share within 1 % of fsmc's
