# The learner-budget study (issue 44): TemporalOT at 0.5 updates per agent step on the two
# tasks where the authors' TemporalOT is highest (stick-push 9.77, door-close 7.13), at its
# tuned eps 0.01; every other setting the comparison's.
#   seqreward sweep experiments/metaworld-budget-tot.yaml --out results/metaworld-budget/temporal-ot-0.5 --workers 2
description: Meta-World budget study - TemporalOT at 0.5 updates/step, 2 tasks x 3 seeds
env: metaworld
tasks: [stick-push, door-close]
rewards: [temporal-ot]
seeds: [0, 1, 2]
steps: 150000
misalign: medium
updates_per_step: 0.5
tau_reward: 0.1
per_reward:
  temporal-ot: {reward_options: {eps: 0.01}}
algo: crossq
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
