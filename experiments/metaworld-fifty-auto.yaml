# Issue 45's prospective test, its second sweep: `--reward auto` on the five tasks whose
# recommended reward is none of experiments/metaworld-fifty.yaml's rows (another reward, or ORCA
# at another temperature: the `auto` rows of docs/diagnosis/predictions-fifty.csv, committed
# before any run). Each run diagnoses its own demo and trains the recommendation; every other
# setting is experiments/metaworld-fifty.yaml's (0.125 updates per agent step, seeds 0-1).
#   seqreward sweep experiments/metaworld-fifty-auto.yaml --out results/metaworld-fifty/auto --workers 2
description: Meta-World prospective test - the recommendation (--reward auto) on 5 tasks x 2 seeds
env: metaworld
tasks: [button-press-wall, coffee-button, door-unlock, peg-unplug-side, plate-slide]
rewards: [auto]
seeds: [0, 1]
steps: 150000
misalign: fast
sections: 3
misalign_seed: 0
updates_per_step: 0.125
algo: crossq
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
