"""Stable-Baselines3 baselines for ``AiboApproachBall-v0`` and the agent comparison.

- :mod:`baselines.algos`: the SB3 algorithms, one table (``ALGOS``: DQN, PPO, A2C,
  QR-DQN); each has its RL Zoo style hyperparameter file ``baselines/<algo>.yml``
  (:mod:`baselines.hyperparams` reads them).
- :mod:`baselines.wrappers`: the fixed observation scaling every deep-RL agent sees.
- :mod:`baselines.train`: train one SB3 agent (``python -m baselines.train``), with
  held-out periodic evaluation, a learning-curve CSV and TensorBoard logs.
- :mod:`baselines.agents`: the registry of comparable agents (random, handcrafted fuzzy
  controller, the fuzzy actor-critic learner twice, one agent per ``ALGOS`` entry).
- :mod:`baselines.experiment`, :mod:`baselines.stats`, :mod:`baselines.report`: the
  experiment harness (jobs, run folders, cache rule, backends), its statistics and its
  report, shared by :mod:`baselines.compare` and the benchmark studies.
- :mod:`baselines.compare`: agents x seeds on the shared evaluation protocol
  (``python -m baselines.compare --preset quick``; presets in ``baselines/presets.yml``).

The same hyperparameter files drive ``baselines.train`` and
``python -m rl_zoo3.train --conf-file ...``.
"""
