"""Training runs of the learned agents (PPO, residual PPO): orchestration, learning curve, report.

=============  ===================================================================================
module         concept
=============  ===================================================================================
``run``        :func:`train_from_config`: run folders, the shipped-model guard, signals, outputs
``plots``      :func:`plot_learning_curve` (``learning_curve.png``)
``report``     :func:`evaluation_table` (the table of ``models/README.md``)
=============  ===================================================================================

The config, the VecEnv wrappers and the callbacks are the agents' (:mod:`agents.ppo`).
"""

from fsmc_gym.experiments.training.plots import plot_learning_curve
from fsmc_gym.experiments.training.report import evaluation_table
from fsmc_gym.experiments.training.run import RUNS_DIR, TrainingInterrupted, check_out_folder, \
    default_run_folder, reference_metrics, train_from_config

__all__ = ["RUNS_DIR", "TrainingInterrupted", "check_out_folder", "default_run_folder", "evaluation_table", "plot_learning_curve",
           "reference_metrics", "train_from_config"]
