# QR-DQN (sb3-contrib) hyperparameters for AiboApproachBall-v0, in RL Zoo format (keyed by
# env id).
#
# Used by `python -m baselines.train --algo qrdqn` and by
# `python -m rl_zoo3.train --algo qrdqn --env AiboApproachBall-v0 --gym-packages envs
#  --conf-file baselines/sb3/qrdqn.yml`.
#
# How chosen: three candidates on a tuning seed (100, never a reported seed; 30k env steps,
# 50 held-out episodes at the end, 20 every 5k steps; 2026-12-16), all with this fixed
# observation scaling:
# (a) the shipped DQN settings (baselines/sb3/dqn.yml) with 50 quantiles: 32 % success at 30k
#     (20-45 % along the way);
# (b) the same with lr 2.5e-4 and 25 quantiles: 85 % at 5k steps, 75 % at 10k, 65 % at
#     25k, 96 % (37.8 commands to the ball) at 30k;
# (c) the RL Zoo's CartPole-v1 QR-DQN settings (lr 2.3e-3, 10 quantiles, target copy every
#     10 steps, 128 gradient steps every 256 env steps): 0-20 % up to 15k steps (stopped).
# (b) is used below. Like DQN here, it learns fast and then oscillates (docs/baselines.md
# explains why the absorbing ending makes value-based agents fragile). A small check, not a
# search. Since 2026-12-17 its rewards are divided by the goal value, as DQN's (ScaleReward
# below; its quantile Huber loss saturates on the goal's 28.4 as DQN's Huber loss does): on
# tuning seeds 100 and 101, 100 % / 40.1 and 99 % / 51.3 commands (the full comparison had
# ended at 33-100 % without it; docs/baselines.md "PPO and DQN, revisited").
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them): the
# absorbing goal step pays (1500 / 5280) / (1 - gamma), the value of staying at the goal size.
# n_timesteps is the documented training budget (see docs/baselines.md).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 1
  # Innermost first (the RL Zoo's list form); ScaleReward as in dqn.yml.
  env_wrapper:
    - baselines.sb3.wrappers.ScaleObservation
    - baselines.sb3.wrappers.ScaleReward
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
  learning_rate: 2.5e-4
  buffer_size: 50000
  learning_starts: 100
  batch_size: 64
  train_freq: 4
  gradient_steps: 1
  target_update_interval: 1000
  exploration_fraction: 0.2
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  gamma: 0.99
  policy_kwargs:
    n_quantiles: 25
