# Residual PPO: the fuzzy SMC's action plus a learned correction of at most 5 % of the torque limit.
TaskSpaceTwoLink-v0:
  n_envs: 8
  n_timesteps: 2.0e6
  policy: MlpPolicy
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(log_std_init=-3, net_arch=[64, 64])"
  learning_rate: 3.0e-4
  n_steps: 512
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  seed: 0
  scenario: randomized
  env_kwargs: {horizon: 3.0}
  residual: {fraction: 0.05, base: fsmc, zero_init: true}
  eval: {freq: 100000, scenarios: [paper, randomized], seeds: [0, 1, 2], best_metric: max_abs_error}
