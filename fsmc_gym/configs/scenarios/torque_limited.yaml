# Test suite (issue 24 item 1): the heavy disturbance on drives sized below the task's peaks, so that the
# torque limit binds: 220 / 50 N m, where with the 1500 N m drives of every other scenario (which no agent
# came near) the smooth laws peak at 230-270 / 56-73 N m (joint 1's gravity load plus the 40 N disturbance
# through the arm) and the classic SMC at 513 / 144. Every agent's command is clipped on joint 2 for
# about 1 % of the time, the classic SMC's on both joints for 12-20 %: saturation and anti-windup are
# exercised. The score's HF term is per this scenario's larger limit (leaderboard/score.py), so HF torque
# here costs about seven times what it costs elsewhere: the torque actually available. Learned agents
# command the torques they learned, clipped (agents/ppo/agent.py, torque_gain).
# On the heavy_disturbance scenario (hardware.yaml's sensors and drives; its DAC step of 0.0458 N m kept).
name: torque_limited
base: heavy_disturbance
torque_limit: [220.0, 50.0]
