# A sweep of PPO's learning rate (python -m baselines.sweep): 4 configurations x 1 seed,
# 10k env steps each, a held-out learning-curve point every 2k steps. On Ray, ASHA stops
# the configurations whose curve falls behind at 2k, 4k and 8k env steps. The measured run
# is in docs/ray.md.
name: ppo_lr
agents: [ppo]
seeds: [0]
budget: 10000
eval_freq: 2000
eval_episodes: 10
final_eval_episodes: 50
metric: mean_return
search: grid
params:
  ppo:
    learning_rate: [0.0001, 0.0003, 0.001, 0.003]
asha:
  grace_period: 2000
  reduction_factor: 2
