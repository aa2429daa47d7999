# A hyperparameter sweep of PPO's learning rate and rollout length (python -m baselines.sweep).
# 6 configurations x 2 seeds, 20k env steps each; on Ray, ASHA stops the configurations whose
# held-out learning curve falls behind after 5k, 10k env steps. docs/ray.md has the commands.
name: ppo_lr
agents: [ppo]
seeds: [0, 1]
budget: 20000
eval_freq: 2500
eval_episodes: 10
final_eval_episodes: 50
metric: mean_return
search: grid
params:
  ppo:
    learning_rate: [0.0001, 0.0003, 0.001]
    n_steps: [128, 512]
asha:
  grace_period: 5000
  reduction_factor: 2
