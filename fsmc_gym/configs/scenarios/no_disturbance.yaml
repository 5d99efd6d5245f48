# Test suite: the paper circle with no disturbance at all. Tests that an agent does not rely on (or
# compensate for) the paper's 4 sin t when it is absent; a robust controller should only do better.
name: no_disturbance
disturbance: null
