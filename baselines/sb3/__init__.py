"""The Stable-Baselines3 agents: algorithms, hyperparameters, training and model files.

- :mod:`baselines.sb3.algos`: the ``ALGOS`` table; each algorithm has its RL Zoo style
  hyperparameter file ``baselines/sb3/<algo>.yml`` (:mod:`baselines.sb3.hyperparams`);
- :mod:`baselines.sb3.training`: one training run (``python -m baselines.train``);
- :mod:`baselines.sb3.evaluation`: the held-out learning curve during training;
- :mod:`baselines.sb3.selection`: the best snapshot on validation episodes;
  :mod:`baselines.sb3.periodic`: the callbacks' rollout-boundary schedule;
- :mod:`baselines.sb3.policy`: a finished run as a policy; :mod:`baselines.sb3.model_files`:
  saving and loading ``model.zip`` with its recorded SHA-256;
- :mod:`baselines.sb3.wrappers`, :mod:`baselines.sb3.extractors`: observation scaling and
  the small CNNs of the pixel agents.
"""
