# Test suite: the paper circle with no disturbance at all. Tests that an agent does not rely on (or
# compensate for) the paper's 4 sin t when it is absent; a robust controller should only do better.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, a 3 ms torque lag).
name: no_disturbance
base: hardware
disturbance: null
