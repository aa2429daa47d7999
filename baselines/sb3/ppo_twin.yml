# PPO pre-trained on the kinematic twin, then trained on AiboApproachBall-v0 (RL Zoo
# format plus this project's two pre-training keys, so not a file for rl_zoo3).
#
# Used by `python -m baselines.train --algo ppo_twin` and by the comparison's agent
# ppo_twin: `pretrain_steps` env steps on AiboApproachBallKinematic-v0 (envs.kinematic,
# docs/twin.md), then n_timesteps on MuJoCo with the same model and optimiser state; the
# learning curve and the comparison's env steps count MuJoCo steps only.
#
# How chosen: ppo.yml's settings unchanged (a test ties them), so the pre-training is the
# only difference. 100k twin steps (about 2.5 minutes): after 30k (what PPO needs on
# MuJoCo itself) the twin-only model reached 85-95 % held-out success on MuJoCo in
# seeds 0-4, after 100k 100 % in seeds 0 and 1 (100 episodes each; docs/twin.md; measured
# with ppo.yml's earlier learning rate, 3e-4).
AiboApproachBall-v0:
  n_timesteps: 30000
  pretrain_env: AiboApproachBallKinematic-v0
  pretrain_steps: 100000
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
