"""Stable-Baselines3 baselines for ``AiboApproachBall-v0`` and the agent comparison.

- :mod:`baselines.wrappers`: the fixed observation scaling every deep-RL agent sees.
- :mod:`baselines.train`: train one DQN or PPO agent (``python -m baselines.train``),
  with held-out periodic evaluation, a learning-curve CSV and TensorBoard logs.
- :mod:`baselines.agents`: the registry of comparable agents (random, handcrafted fuzzy
  controller, DQN, PPO; slots for the fuzzy actor-critic learner).
- :mod:`baselines.compare`: agents x seeds on the shared evaluation protocol
  (``python -m baselines.compare --preset quick``), with tables and plots
  (:mod:`baselines.report`).

Hyperparameters live in RL Zoo format beside this file (``dqn.yml``, ``ppo.yml``), so the
same files drive ``baselines.train`` and ``python -m rl_zoo3.train --conf-file ...``.
"""
