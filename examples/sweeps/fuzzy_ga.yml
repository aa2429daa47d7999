# A random search over the fuzzy learner's GA (python -m baselines.sweep): population,
# mutation rate and size, and trials per individual; 6 draws x 1 seed, 20k env steps each.
name: fuzzy_ga
agents: [fuzzy_ga_speed]
seeds: [0]
budget: 20000
eval_freq: 2500
eval_episodes: 10
final_eval_episodes: 50
metric: success_rate
search: random
samples: 6
random_seed: 0
params:
  fuzzy_ga_speed:
    population: {randint: [4, 13]}
    p_m: {uniform: [0.05, 0.5]}
    sigma_fraction: {loguniform: [0.03, 0.3]}
    trials: [1, 2, 3]
asha:
  grace_period: 5000
  reduction_factor: 2
