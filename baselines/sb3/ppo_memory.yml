# PPO on the memory observation (envs.memory: [theta, d], the pan and ball size at the
# last sighting, and a count of each command since then), in RL Zoo format (keyed by env
# id), beside ppo.yml (the [theta, d] agent).
#
# Used by `python -m baselines.train --algo ppo_memory` and by the comparison's agent
# ppo_memory. The wrapper list, innermost first: envs.memory.MemoryObservation adds the
# memory from the env's own [theta, d] and the commands given (nothing privileged);
# ScaleObservation scales it (baselines/sb3/wrappers.py, scale_memory_observation). The
# held-out evaluation runs the plain env: the loaded policy keeps the same memory itself
# (envs.memory.MemoryPolicy, baselines/sb3/policy.py).
#
# How chosen: not tuned. ppo.yml's settings unchanged (a test ties them), so the
# observation is the only difference between the two rows of the comparison.
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpPolicy
  n_envs: 2
  env_wrapper:
    - envs.memory.MemoryObservation
    - baselines.sb3.wrappers.ScaleObservation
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
