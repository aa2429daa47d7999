"""Stable-Baselines3 agents for ``AiboApproachBall-v0`` and the comparison of every agent.

The commands (each ``python -m baselines.<name>``):

- :mod:`baselines.compare`: agents x seeds on the shared held-out episodes
  (``--preset quick``; presets in ``baselines/presets.yml``);
- :mod:`baselines.train`: train one SB3 agent with a held-out learning curve;
- :mod:`baselines.sweep`: hyperparameter sweeps, locally or on Ray Tune with ASHA;
- :mod:`baselines.failures`: how each failed held-out episode of a run ended.

The libraries behind them:

- :mod:`baselines.agents`: the registry of comparable agents (fixed controllers, the
  fuzzy learners, one agent per SB3 algorithm);
- :mod:`baselines.sb3`: the SB3 side (the ``ALGOS`` table and one RL Zoo style YAML per
  algorithm, training, the held-out curve, best-snapshot selection, model files);
- :mod:`baselines.harness`: the experiment harness (jobs, fingerprints and the cache rule,
  local and Ray backends, statistics, the report), shared with the benchmark studies.

The same hyperparameter files drive ``baselines.train`` and
``python -m rl_zoo3.train --conf-file ...``. The module paths of 0.1 (``baselines.harness.jobs``,
``baselines.sb3.algos``, ...) are deprecated aliases until 0.3.0.
"""
