# PPO hyperparameters for AiboApproachBall-v0, in RL Zoo format (keyed by env id).
#
# Used by `python -m baselines.train --algo ppo` and by
# `python -m rl_zoo3.train --algo ppo --env AiboApproachBall-v0 --gym-packages envs
#  --conf-file baselines/sb3/ppo.yml`.
#
# How chosen: the settings of a feasibility study on a prototype of this env (PPO reached
# 100 % held-out success at ~20k env steps with the absorbing episode ending and this fixed
# observation scaling; raw observations were unstable): 2 envs x 256 steps per rollout,
# minibatch 64, 10 epochs, SB3 defaults otherwise; then the learning rate, 3e-4 -> 1e-3
# (2026-12-17): with 3e-4 the full comparison's five seeds needed 28.2 commands to the
# ball (1.10x the handcrafted controller) and one was at 97 %. On tuning seeds (100-104,
# never reported), lr 1e-3 against 3e-4 and four other variants: docs/baselines.md
# ("PPO and DQN, revisited"), `python -m baselines.sweep examples/sweeps/ppo_tuning.yml`.
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them): the
# absorbing goal step pays (1500 / 5280) / (1 - gamma), the value of staying at the goal size.
# n_timesteps is the documented training budget (see docs/baselines.md for the measured
# learning curves).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 2
  env_wrapper: baselines.sb3.wrappers.ScaleObservation
  # A Python literal string, as the RL Zoo evaluates it (Monitor needs a tuple).
  monitor_kwargs: "{'info_keywords': ('is_success', 'commands_to_success')}"
  # The best snapshot over the second half of training, on 25 validation episodes
  # (training seeds) every 2500 env steps; their env steps are counted apart
  # (baselines/sb3/selection.py, docs/baselines.md "The best snapshot").
  callback:
    - baselines.sb3.selection.KeepBestOnValidation:
        eval_freq: 2500
        n_episodes: 25
        start_fraction: 0.5
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 1.0e-3
  clip_range: 0.2
  ent_coef: 0.0
