# Issue 23: what aligned demonstrations change (ORCA's second table): the same setting as
# experiments/metaworld-cpu.yaml with the scripted demo kept whole (every other simulator frame),
# on two tasks: 2 x 5 x 3 = 30 runs (~2.6 hours with 2 workers).
#   seqreward sweep experiments/metaworld-aligned.yaml --out results/metaworld-aligned --workers 2
description: Meta-World, aligned demos - button-press and door-close, 5 rewards x 3 seeds
env: metaworld
tasks: [button-press, door-close]
rewards: [sdtw+, orca, temporal-ot, ot, dtw]
seeds: [0, 1, 2]
steps: 150000
algo: crossq
misalign: none
tau_reward: 0.1
# Each reward's tuned value (docs/metaworld/tuning.csv, from results/metaworld-tuning; the test
# suite checks they agree): ORCA tau 0.3, SDTW+ soft-DTW gamma 0.1, TemporalOT eps 0.01, OT and
# DTW the default tau 0.1.
per_reward:
  orca: {tau_reward: 0.3}
  sdtw+: {reward_options: {gamma: 0.1}}
  temporal-ot: {reward_options: {eps: 0.01}}
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
