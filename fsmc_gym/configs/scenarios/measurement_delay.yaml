# Test suite (issue 24 item 1): the hardware base with the measurement seen 5 control periods late (5 ms at
# 1 kHz): the observation at step n shows what the sensors measured at step n - 5. The class of a
# torque-controlled arm whose state reaches the controller over a fieldbus and a filter chain (the Panda's
# 1 kHz interface has a few ms of round trip); a high-gain law tuned without delay meets its phase margin.
# On the test split's hardware base (hardware.yaml: sensor noise on every channel, 3 ms torque lag).
name: measurement_delay
base: hardware
sensors:
  delay: 5
