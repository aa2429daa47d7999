# A2C hyperparameters for AiboApproachBall-v0, in RL Zoo format (keyed by env id).
#
# Used by `python -m baselines.train --algo a2c` and by
# `python -m rl_zoo3.train --algo a2c --env AiboApproachBall-v0 --gym-packages envs
#  --conf-file baselines/sb3/a2c.yml`.
#
# How chosen: two candidates on a tuning seed (100, never a reported seed; 30k env steps,
# 50 held-out episodes, 2026-12-16), both with this fixed observation scaling:
# (a) SB3's A2C defaults (lr 7e-4, RMSprop, no GAE, no entropy bonus) with 4 envs x 8
#     steps per update: 100 % success, 31.7 commands to the ball (100 % from 5k steps on);
# (b) PPO-like rollouts, 2 envs x 32 steps, lr 3e-4, GAE 0.95: 100 % success, 33.9
#     commands (slower to get there: 35 % at 10k steps where (a) was at 100 %).
# (a) is used below. A small check, not a search: see docs/baselines.md.
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them): the
# absorbing goal step pays (1500 / 5280) / (1 - gamma), the value of staying at the goal size.
# n_timesteps is the documented training budget (see docs/baselines.md).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 4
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
  n_steps: 8
  learning_rate: 7.0e-4
  gae_lambda: 1.0
  ent_coef: 0.0
  gamma: 0.99
