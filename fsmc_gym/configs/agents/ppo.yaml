# PPO from scratch (`fsmc-gym train ppo --config configs/agents/ppo.yaml`): an MLP policy on the
# observation whose action is the normalized joint torque itself -- no model, no feed-forward, no
# classical controller. The observation is divided by fixed physical scales before the network
# (fsmc_gym.scaling.DEFAULT_OBSERVATION_SCALING: errors in mm, error rates in cm/s, torques / 500 N m,
# the time t dropped), so VecNormalize normalizes rewards only.
TaskSpaceTwoLink-v0:
  n_envs: 8
  n_timesteps: 3.0e6            # ~8-10 min on this 2-core CPU (models/README.md)
  policy: MlpPolicy
  normalize: "dict(norm_obs=False, norm_reward=True)"
  policy_kwargs: "dict(log_std_init=-2, net_arch=[64, 64])"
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
  env_kwargs:                   # the full 10 s (1.6 laps of the circle; 3 s covered half of it and the
                                # policy failed on the other half); a wider torque-rate scale so the
    reward: {torque_rate_scale: 100.0}   # chattering term is not saturated by exploration noise
  eval:
    freq: 100000
    split: validation           # held out: the leaderboard's validation split (configs/leaderboard.yaml)
    seeds: {paper: [1000], randomized: [1000, 1001, 1002]}   # validation seeds; paper is deterministic
    best_metric: rmse
    max_hf_share: 0.01          # keep only models that do not chatter on any eval episode
