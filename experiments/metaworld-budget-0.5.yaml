# The learner-budget study (issue 44): ORCA and the env's own reward at ORCA's update ratio
# (0.5 updates per agent step: 75k updates in 150k steps), on ORCA's four unreproduced tasks
# and its two weakest learned ones; every other setting the comparison's
# (experiments/metaworld-cpu.yaml), ORCA at its tuned tau 0.3.
#   seqreward sweep experiments/metaworld-budget-0.5.yaml --out results/metaworld-budget/ratio-0.5 --workers 2
description: Meta-World budget study - ORCA and env at 0.5 updates/step, 6 tasks x 3 seeds
env: metaworld
tasks: [door-lock, basketball, door-open, lever-pull, window-open, push]
rewards: [orca, env]
seeds: [0, 1, 2]
steps: 150000
misalign: medium
updates_per_step: 0.5
tau_reward: 0.1
per_reward:
  orca: {tau_reward: 0.3}
algo: crossq
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
