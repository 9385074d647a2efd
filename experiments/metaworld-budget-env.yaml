# The learner-budget study (issue 44), its ceiling: Meta-World v3's own dense reward (--reward
# env, unscaled) on ORCA's ten tasks at the comparison's settings (experiments/metaworld-cpu.yaml:
# CrossQ, 150k agent steps, 0.125 updates per agent step = 18.7k updates). Predictions:
# docs/metaworld/predictions-budget.csv, committed before the first record.
#   seqreward sweep experiments/metaworld-budget-env.yaml --out results/metaworld-budget/env-0.125 --workers 2
description: Meta-World budget study - the env's own reward, 10 tasks x 3 seeds, 0.125 updates/step
env: metaworld
tasks: [button-press, door-close, window-open, door-lock,
        door-open, lever-pull, hand-insert, push, basketball, stick-push]
rewards: [env]
seeds: [0, 1, 2]
steps: 150000
misalign: medium
updates_per_step: 0.125
algo: crossq
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
