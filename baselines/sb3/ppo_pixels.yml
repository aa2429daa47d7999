# PPO on the robot's view (observation_mode="pixels": the 88 x 60 ball mask, uint8), in
# RL Zoo format (keyed by env id), beside ppo.yml (the [theta, d] agent).
#
# policy_kwargs names the features extractor by dotted path;
# baselines.sb3.extractors.resolve_policy_kwargs imports it (SB3's NatureCNN is too coarse for 88 x 60, see that
# module). No env_wrapper: SB3 scales uint8 images by 1/255 itself (normalize_images),
# and baselines.sb3.wrappers.ScaleObservation is for the [theta, d] observation.
#
# How chosen: not tuned. ppo.yml's rollout and optimisation settings, so the two rows of
# the comparison differ in the observation and the network only. Measured on a busy
# 2-core VM, 2026-12-16, `python examples/ppo_pixels.py --timesteps 10000 --seed S`
# (100 held-out episodes): seed 0 43 % success (142 commands to the ball, 387 s of
# training), seed 1 4 % (162 commands, 479 s);
# the [theta, d] agent of ppo.yml is past 90 % by about 4k steps. Two seeds, 10k steps:
# an indication, not a measurement; the comparison's row is the measurement.
AiboApproachBall-v0:
  n_timesteps: 30000
  policy: CnnPolicy
  n_envs: 2
  env_kwargs:
    observation_mode: pixels
  # A Python literal string, as the RL Zoo evaluates it (Monitor needs a tuple).
  monitor_kwargs: "{'info_keywords': ('is_success', 'commands_to_success')}"
  policy_kwargs:
    features_extractor_class: baselines.sb3.extractors.SmallCNN
    features_extractor_kwargs:
      features_dim: 128
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
