# Test suite: the paper scenario with a 2 ms control period (500 Hz instead of 1 kHz; 5000 steps in
# 10 s). Tests sensitivity to the sampling rate: a discrete SMC's chattering band grows with the
# period, and a learned agent sees steps twice as long as in training.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: control_period_2ms
base: hardware
control_period: 0.002
