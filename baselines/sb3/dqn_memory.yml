# DQN on the memory observation (envs.memory: [theta, d], the pan and ball size at the
# last sighting, and a count of each command since then), in RL Zoo format (keyed by env
# id), beside dqn.yml (the [theta, d] agent).
#
# Used by `python -m baselines.train --algo dqn_memory` and by the comparison's agent
# dqn_memory. The wrapper list, innermost first: envs.memory.MemoryObservation adds the
# memory from the env's own [theta, d] and the commands given (nothing privileged);
# ScaleObservation scales it (baselines/sb3/wrappers.py, scale_memory_observation);
# ScaleReward as in dqn.yml. The held-out evaluation runs the plain env: the loaded policy
# keeps the same memory itself (envs.memory.MemoryPolicy, baselines/sb3/policy.py).
#
# How chosen: not tuned. dqn.yml's settings unchanged (a test ties them), so the
# observation is the only difference between the two rows of the comparison.
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 1
  # Innermost first (the RL Zoo's list form). ScaleReward: rewards in units of the goal
  # value (the goal step pays 1): the Huber loss's gradient no longer saturates on it.
  env_wrapper:
    - envs.memory.MemoryObservation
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
