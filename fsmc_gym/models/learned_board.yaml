# The learned agents' board (issue 16 item 8): ppo, ppo-residual and the fuzzy SMC on the test split of
# configs/leaderboard.yaml (the same splits, episodes and score), for models/README.md's figures:
#     fsmc-gym leaderboard --config fsmc_gym/models/learned_board.yaml --workers 1 --out /tmp/ppo3-board
#     python -m fsmc_gym.experiments.training.paired /tmp/ppo3-board      # per scenario: paired CI vs fsmc
agents: [fsmc, ppo, ppo-residual]
splits:
  training:
    scenarios: [training]
    seeds: [0, 999]
  validation:
    scenarios: [validation, randomized, val_step_disturbance, val_band_disturbance, val_circle_fast,
                val_near_singularity, val_control_period_2ms, val_stress, val_friction, val_payload]
    seeds: [1000, 1999]
  test:
    scenarios: [paper, circle_reverse, circle_fast, circle_offset, figure_eight, point_to_point,
                disturbance_shift, no_disturbance, heavy_disturbance, arm_beyond, control_period_2ms,
                heavy_noise, actuator_lag, step_disturbance, band_disturbance, near_singularity, stress,
                stiction, payload, torque_limited, measurement_delay, filtered_velocity]
    seeds: [2000, 2999]
episodes: 5
backend: analytic
horizon: null
cutoff_hz: 10.0
chattering_weight: 10.0
dac_bits: 16
chatter_share: 0.5
