# Test suite: the paper scenario with joint drives that cannot follow a command instantly: a 7 ms
# first-order torque lag (lag u' = u_cmd - u; a current loop and motor electrical time constant) and a
# torque-rate limit of 2e5 N m/s per joint (200 N m per 1 ms period: full scale in 7.5 ms, the lag's
# own scale). Tests chattering for the classical reason: a discontinuous SMC's switching meets
# unmodelled actuator dynamics and becomes a limit cycle in the applied torque.
name: actuator_lag
actuators:
  lag: 0.007
  rate_limit: 200000.0
