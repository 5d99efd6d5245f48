# TSK fuzzy sliding-mode control (eq. 36-43; DESIGN E3-E5) with Table 2's gains and gamma.
# The force bounds of eq. 40-41 come from the scenario's `force_bound` (override: force_bound=[..]).
agent: fsmc
extends: table2
