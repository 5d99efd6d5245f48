# resolved from configs/agents/ppo_residual.yaml for algo ppo-residual
n_envs: 8
n_timesteps: 4000000
policy: MlpPolicy
normalize: dict(norm_obs=False, norm_reward=True)
policy_kwargs: dict(log_std_init=-3, net_arch=[64, 64])
learning_rate: lin_3.0e-4
n_steps: 512
batch_size: 512
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
seed: 0
scenario: randomized
env_kwargs:
  reward:
    torque_rate_scale: 100.0
residual:
  fraction: 0.05
  base: fsmc
  zero_init: true
eval:
  freq: 100000
  scenarios:
  - paper
  - randomized
  seeds:
    paper:
    - 0
    randomized:
    - 100
    - 101
    - 102
  best_metric: max_abs_error
  max_chattering_ratio: 1.01
