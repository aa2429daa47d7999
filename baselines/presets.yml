# Presets of `python -m baselines.compare --preset NAME` (data, not code).
#
# agents: "all" (every registered agent, in registry order) or a list of names.
# budgets: env-step budget per agent kind (sb3, fuzzy) or per agent name (a name wins);
#   an agent named in neither gets its default (for SB3: n_timesteps of its YAML).
# train_env: the env the learners train on: AiboApproachBall-v0 (MuJoCo, the default) or
#   AiboApproachBallKinematic-v0 (the kinematic twin, docs/twin.md); the budgets are env
#   steps of it. Every evaluation (learning curve, final) is on MuJoCo either way.
# pretrain_budget: env steps on the kinematic twin of the agents that pre-train there
#   (e.g. ppo_twin) before their budget on MuJoCo; default: the agent's (its YAML's
#   pretrain_steps).
# eval_freq / eval_episodes / eval_schedule: the learning curve (held-out evaluation every
#   eval_freq env steps, or with eval_schedule "doubling" at eval_freq x 1, 2, 4, ... and
#   at the end, on eval_episodes episodes); final_eval_episodes: each job's final
#   evaluation, one number or one per agent name or kind with a default.
# The times in the descriptions are measured by the command that runs the preset, on the
# project's 2-core VM (docs/benchmarks.md, "The comparison's turnaround").
micro:
  description: >-
    a smoke test of the whole pipeline: tiny budgets on the twin, a few evaluation
    episodes; its numbers mean nothing
  agents: all
  seeds: [0]
  budgets: {sb3: 512, dqn: 256, qrdqn: 256, fuzzy: 4000}
  pretrain_budget: 4000
  train_env: AiboApproachBallKinematic-v0
  eval_freq: 256
  eval_schedule: doubling
  eval_episodes: 2
  final_eval_episodes: 3
quick:
  description: >-
    the README's comparison, every agent of the full preset (about 5 minutes with 2
    workers on the 2-core VM): 3 seeds, 10k env steps per learner on the kinematic twin, 5-episode MuJoCo learning-curve
    evaluations at 0, 1k, 2k, 4k, 8k and 10k steps, 30-episode MuJoCo final evaluation
  agents: [random, handcrafted, oracle_search, privileged_bearing, fuzzy_ahc_paper,
           fuzzy_ga_speed, dqn, ppo, a2c, qrdqn]
  seeds: [0, 1, 2]
  budgets: {sb3: 10000, fuzzy: 10000}
  train_env: AiboApproachBallKinematic-v0
  eval_freq: 1000
  eval_schedule: doubling
  eval_episodes: 5
  final_eval_episodes: 30
full:
  description: >-
    the documented comparison (about 26 minutes with 2 workers on the 2-core VM): 5 seeds,
    30k env steps per SB3 learner and 50k per fuzzy learner on the kinematic twin, 10-episode MuJoCo learning-curve
    evaluations at 0, 1k, 2k, 4k, ..., 16k steps and at the end, 200-episode MuJoCo final
    evaluation (100 for the random policy and the paper's learner, which rarely reach
    the ball and so play 140-180 commands an episode)
  agents: [random, handcrafted, oracle_search, privileged_bearing, fuzzy_ahc_paper,
           fuzzy_ga_speed, dqn, ppo, a2c, qrdqn]
  seeds: [0, 1, 2, 3, 4]
  budgets: {sb3: 30000, fuzzy: 50000}
  train_env: AiboApproachBallKinematic-v0
  eval_freq: 1000
  eval_schedule: doubling
  eval_episodes: 10
  final_eval_episodes: {default: 200, random: 100, fuzzy_ahc_paper: 100}
full_mujoco:
  description: >-
    the full preset's agents trained on MuJoCo itself instead of the twin (about 95
    minutes of compute, 50 with 2 workers on a 2-core machine): 5 seeds, 30k MuJoCo env
    steps per SB3 learner and 50k per fuzzy learner, 20-episode learning-curve
    evaluations every 2k steps, 100-episode final evaluation
  agents: [random, handcrafted, oracle_search, privileged_bearing, fuzzy_ahc_paper,
           fuzzy_ga_speed, dqn, ppo, a2c, qrdqn]
  seeds: [0, 1, 2, 3, 4]
  budgets: {sb3: 30000, fuzzy: 50000}
  eval_freq: 2000
  eval_episodes: 20
  final_eval_episodes: 100
pixels:
  description: >-
    PPO on the 88 x 60 ball mask (observation_mode "pixels"), the course kit's pixel
    agent, with the quick preset's seeds, budget and evaluation; a CNN run costs about 10x
    a [theta, d] run, so it has a preset of its own
  agents: [ppo_pixels]
  seeds: [0, 1, 2]
  budgets: {sb3: 10000}
  eval_freq: 1000
  eval_episodes: 10
  final_eval_episodes: 50
twin:
  description: >-
    train on the kinematic twin first (issue 12's sim-to-real study, docs/twin.md): PPO
    on MuJoCo only and PPO pre-trained on the twin (100k twin env steps, its YAML's), 5
    seeds, 30k MuJoCo env steps each,
    20-episode learning-curve evaluations every 1024 steps (two PPO rollouts), 100-episode
    final evaluation; `python benchmarks/twin_finetune.py` runs it and prints the MuJoCo
    steps each needs to 95 % held-out success
  agents: [ppo, ppo_twin]
  seeds: [0, 1, 2, 3, 4]
  budgets: {sb3: 30000}
  eval_freq: 1024
  eval_episodes: 20
  final_eval_episodes: 100
twin_fuzzy:
  description: >-
    the speed-fitness fuzzy GA on MuJoCo only and pre-trained on the kinematic twin (50k
    twin env steps) first, 5 seeds, 10k MuJoCo env steps each, 20-episode learning-curve
    evaluations every 1000 steps, 100-episode final evaluation; `python
    benchmarks/twin_finetune.py --preset twin_fuzzy` runs it
  agents: [fuzzy_ga_speed, fuzzy_ga_twin]
  seeds: [0, 1, 2, 3, 4]
  budgets: {fuzzy: 10000}
  pretrain_budget: 50000
  eval_freq: 1000
  eval_episodes: 20
  final_eval_episodes: 100
memory_quick:
  description: >-
    memory from the robot's own senses (issue 26), a first look: the handcrafted
    controller, DQN and PPO on [theta, d], on the sighting memory (envs.memory) and
    RecurrentPPO, 3 seeds, 10k env steps per learner on the kinematic twin, 5-episode
    MuJoCo learning-curve evaluations at 0, 1k, 2k, 4k, 8k and 10k steps, 100-episode
    MuJoCo final evaluation (20 minutes with 2 workers on the busy 2-core VM)
  agents: [handcrafted, dqn, ppo, recurrent_ppo, dqn_memory, ppo_memory]
  seeds: [0, 1, 2]
  budgets: {sb3: 10000}
  train_env: AiboApproachBallKinematic-v0
  eval_freq: 1000
  eval_schedule: doubling
  eval_episodes: 5
  final_eval_episodes: 100
memory:
  description: >-
    memory from the robot's own senses (issue 26), the measurement: the full preset's
    settings (5 seeds, 30k env steps per SB3 learner and 50k for the fuzzy GA on the
    kinematic twin, 10-episode MuJoCo learning-curve evaluations at 0, 1k, 2k, 4k, ...,
    16k steps and at the end, 200-episode MuJoCo final evaluation) for the handcrafted
    controller and its remembering variant, both privileged references, the
    speed-fitness fuzzy GA on both rule bases, DQN and PPO on [theta, d], DQN and PPO on
    the sighting memory (envs.memory) and RecurrentPPO (about 75 minutes of job time, 40
    with 2 workers on the busy 2-core VM; RecurrentPPO's runs are half of it)
  agents: [handcrafted, remembering, oracle_search, privileged_bearing, fuzzy_ga_speed,
           fuzzy_ga_memory, dqn, ppo, recurrent_ppo, dqn_memory, ppo_memory]
  seeds: [0, 1, 2, 3, 4]
  budgets: {sb3: 30000, fuzzy: 50000}
  train_env: AiboApproachBallKinematic-v0
  eval_freq: 1000
  eval_schedule: doubling
  eval_episodes: 10
  final_eval_episodes: 200
# Suites (python -m baselines.compare --suite NAME): presets with several tasks
# (envs.tasks); every agent runs on every task, the report adds the agents x tasks matrix
# and rliable's aggregates over tasks.
suite:
  description: >-
    the task suite (4 tasks of rising difficulty: AiboApproachBall-v0, randomised
    dynamics, the ball 2.5-3.5 m away, two obstacles): random, handcrafted, both privileged
    references, the fuzzy GA, DQN and PPO, 3 seeds, 10k env steps per learner on each
    task's kinematic twin (the obstacle task's twin is not faithful: docs/twin.md),
    10-episode MuJoCo learning-curve evaluations at 0, 1k, 2k, 4k, 8k and 10k steps,
    60-episode MuJoCo final evaluation
  tasks: [AiboApproachBall-v0, AiboApproachBallRandomDynamics-v0, AiboApproachBallFar-v0,
          AiboApproachBallObstacles-v0]
  agents: [random, handcrafted, oracle_search, privileged_bearing, fuzzy_ga_speed, dqn, ppo]
  seeds: [0, 1, 2]
  budgets: {sb3: 10000, fuzzy: 10000}
  train_env: AiboApproachBallKinematic-v0
  eval_freq: 1000
  eval_schedule: doubling
  eval_episodes: 10
  final_eval_episodes: 60
suite_micro:
  description: >-
    a smoke test of the suite (two tasks, tiny budgets, a few episodes); its numbers mean
    nothing
  tasks: [AiboApproachBall-v0, AiboApproachBallObstacles-v0]
  agents: [random, handcrafted, privileged_bearing, ppo]
  seeds: [0]
  budgets: {sb3: 256}
  eval_freq: 128
  eval_episodes: 2
  final_eval_episodes: 4
