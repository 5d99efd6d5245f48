# Test suite: the hardware base with joint drives that follow a command more slowly still: a 7 ms
# first-order torque lag (lag u' = u_cmd - u) and a torque-rate limit of 2e5 N m/s per joint (200 N m
# per 1 ms period: full scale in 7.5 ms, the lag's own scale). Tests chattering for the classical
# reason: a discontinuous SMC's switching meets unmodelled actuator dynamics and becomes a limit cycle
# in the applied torque.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel; its lag replaced).
name: actuator_lag
base: hardware
actuators:
  lag: 0.007
  rate_limit: 200000.0
