# sb3-contrib's RecurrentPPO (an LSTM policy: the memory is learned) on [theta, d], in RL
# Zoo format (keyed by env id), beside ppo.yml.
#
# Used by `python -m baselines.train --algo recurrent_ppo` and by the comparison's agent
# recurrent_ppo (the RL Zoo calls the algorithm ppo_lstm; not tested with rl_zoo3). The
# policy of a finished run carries the LSTM state over an episode and starts each episode
# from a zero state (baselines/sb3/policy.py, RecurrentModelPolicy), as training does.
#
# How chosen: not tuned. ppo.yml's rollout and optimisation settings (2 envs x 256 steps,
# minibatch 64, 10 epochs, lr 1e-3), so the LSTM is the only difference between the two
# rows of the comparison.
# gamma must equal the env's `gamma` kwarg (aibo_common.spec.DEFAULT_GAMMA; a test ties them).
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: MlpLstmPolicy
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
  # One LSTM layer of 64 units for the actor and one for the critic (sb3-contrib's
  # defaults but the size, which is ppo.yml's hidden width).
  policy_kwargs:
    lstm_hidden_size: 64
    n_lstm_layers: 1
    enable_critic_lstm: true
