"""The experiments layer: what runs agents on scenarios and reports on them.

The leaderboard, the paper reproduction, the oracle stability analysis, training runs, animation and
the ``fsmc-gym`` command line. It may import the agents and the environment core; nothing below it
imports it (the contracts in ``pyproject.toml``, checked by ``tests/test_architecture.py``).
"""
