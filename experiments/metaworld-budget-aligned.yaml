# The learner-budget study (issue 44): ORCA and OT on the aligned demos (every other simulator
# frame) at 0.5 updates per agent step, where both are 0 at 0.125
# (experiments/metaworld-aligned.yaml); ORCA at tau 0.3, OT at the default 0.1.
#   seqreward sweep experiments/metaworld-budget-aligned.yaml --out results/metaworld-budget/aligned-0.5 --workers 2
description: Meta-World budget study - aligned demos, ORCA and OT at 0.5 updates/step, 2 tasks x 3 seeds
env: metaworld
tasks: [button-press, door-close]
rewards: [orca, ot]
seeds: [0, 1, 2]
steps: 150000
misalign: none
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
