# DQN hyperparameters for AiboApproachBall-v0, in RL Zoo format (keyed by env id).
#
# Used by `python -m baselines.train --algo dqn` and by
# `python -m rl_zoo3.train --algo dqn --env AiboApproachBall-v0 --gym-packages envs
#  --conf-file baselines/sb3/dqn.yml`.
#
# How chosen: start from a feasibility study on a prototype of this env (lr 5e-4,
# replay buffer 50k, a gradient step every 4 env steps, target network copied every 1000
# steps, batch 32, exploration 1.0 -> 0.05 over 10 % of the budget; DQN reached 96 %
# held-out success at 20k env steps there). On this env those settings reached 90 % in
# every run but oscillated afterwards (final success 100 / 48 / 63 % on seeds 0-2 at 20k
# steps, quick preset). A two-variant check on a tuning seed (100, never a reported seed;
# 30k steps, 50 held-out episodes) gave: lr 1e-4, batch 64, exploration over 20 % -> 90 %;
# lr 2.5e-4, batch 64, target every 500 steps, exploration over 20 % -> 64 %. The first is
# used below. Revisited on 2026-12-17 (the full comparison's seeds ended at 100 / 100 /
# 43 / 91 / 96 %): rewards divided by the goal value (ScaleReward below: SB3's Huber loss
# saturated on the goal's 28.4, so DQN learned the same policies with the goal paying 28.4
# or 100); on tuning seeds 100-104 (never reported): 85 / 70 % (seeds 100, 101) before,
# 100 / 78 / 100 / 100 / 100 % after. Exploring over 40 % (100 / 98 / 82 / 100 / 81 %), a
# target copy every 500 steps and the RL Zoo's LunarLander settings did no better. The
# screen: docs/baselines.md ("PPO and DQN, revisited"), benchmarks/sb3_screen.py.
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them): the
# absorbing goal step pays (1500 / 5280) / (1 - gamma), the value of staying at the goal size.
# n_timesteps is the documented training budget (see docs/baselines.md).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 1
  # Innermost first (the RL Zoo's list form). ScaleReward: rewards in units of the goal
  # value (the goal step pays 1): the Huber loss's gradient no longer saturates on it.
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
  learning_rate: 1.0e-4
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
