# The learner-budget study (issue 44): ORCA at one update per agent step (CrossQ's own ratio:
# 150k updates) on its four unreproduced tasks; every other setting the comparison's.
#   seqreward sweep experiments/metaworld-budget-1.0.yaml --out results/metaworld-budget/ratio-1.0 --workers 2
description: Meta-World budget study - ORCA at 1.0 updates/step, 4 tasks x 3 seeds
env: metaworld
tasks: [door-lock, basketball, door-open, lever-pull]
rewards: [orca]
seeds: [0, 1, 2]
steps: 150000
misalign: medium
updates_per_step: 1.0
tau_reward: 0.1
per_reward:
  orca: {tau_reward: 0.3}
algo: crossq
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
