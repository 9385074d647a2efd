# Issue 36: the nearest-frame baseline ("Is Optimal Transport Necessary for Inverse
# Reinforcement Learning?", arXiv 2506.06793) beside the alignments, on the first four tasks of
# experiments/metaworld-cpu.yaml with exactly its settings: misaligned demos, CrossQ, 150k steps,
# 3 seeds. Its temperature from its tuning (experiments/metaworld-tuning-nearest.yaml: all three
# values tie at 0 success steps, so the default tau_reward 0.1 stays, the rule OT and DTW went by;
# docs/metaworld/tuning.csv). Into a folder of the comparison's, so its report shows the column.
#   seqreward sweep experiments/metaworld-nearest.yaml --out results/metaworld-cpu/nearest --workers 2
description: Meta-World, misaligned demos - the nearest-frame reward on 4 tasks x 3 seeds
env: metaworld
tasks: [button-press, door-close, window-open, door-lock]
rewards: [nearest]
seeds: [0, 1, 2]
steps: 150000
algo: crossq
misalign: medium
tau_reward: 0.1
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
