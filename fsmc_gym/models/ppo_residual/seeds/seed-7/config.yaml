# resolved from /work/main/fsmc_gym/configs/agents/ppo_residual.yaml for algo ppo-residual
n_envs: 64
n_timesteps: 2000000
policy: MlpPolicy
normalize: dict(norm_obs=False, norm_reward=True)
policy_kwargs: dict(log_std_init=-3, net_arch=[128, 128])
learning_rate: lin_3.0e-4
n_steps: 128
batch_size: 1024
n_epochs: 10
gamma: 0.99
gae_lambda: 0.95
clip_range: 0.2
ent_coef: 0.0
seed: 7
scenario:
- training_hardware
- training_payload
residual:
  fraction: 0.05
  base: fsmc
  zero_init: true
eval:
  freq: 200000
  split: validation
  scenarios:
  - val_friction
  - val_payload
  - val_stress
  - val_circle_fast
  - val_step_disturbance
  seeds:
  - 1000
  - 1001
  best_metric: rmse
  aggregate: worst_ratio
  max_chattering_ratio: 1.1
