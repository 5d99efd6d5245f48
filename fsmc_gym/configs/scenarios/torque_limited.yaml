# Test suite (issue 24 item 1): the heavy disturbance on drives sized to the task, so that the torque
# limit binds: 300 / 80 N m, where with the 1500 N m drives of every other scenario (which no agent came
# near) the smooth laws peak at 230-270 / 56-73 N m (joint 1's gravity load plus the 40 N disturbance
# through the arm, its phase drawn per episode) and the classic SMC at 513 / 144. After the settle window
# the smooth laws' commands are clipped on joint 1 for 2-7 % of the steps in the heaviest episodes, the
# classic SMC's for 84-92 %: saturation and anti-windup are exercised, and no agent loses the arm (at
# 220 / 50 N m every agent terminated 3 of the 5 test episodes: no longer a test of the controllers).
# The score's HF term is per this scenario's larger limit (leaderboard/score.py), so HF torque here costs
# five times what it costs elsewhere: the torque actually available. Learned agents command the torques
# they learned, clipped (agents/ppo/agent.py, torque_gain).
# On the heavy_disturbance scenario (hardware.yaml's sensors and drives; its DAC step of 0.0458 N m kept).
name: torque_limited
base: heavy_disturbance
torque_limit: [300.0, 80.0]
