# Issue 36: the nearest-frame baseline ("Is Optimal Transport Necessary for Inverse
# Reinforcement Learning?", arXiv 2506.06793) beside the alignments, aligned: on the two tasks of
# experiments/metaworld-aligned.yaml with exactly its settings: aligned demos, CrossQ, 150k steps,
# 3 seeds. Its temperature from its tuning (experiments/metaworld-tuning-nearest.yaml: all three
# values tie at 0 success steps, so the default tau_reward 0.1 stays, the rule OT and DTW went by;
# docs/metaworld/tuning.csv). Into a folder of the comparison's, so its report shows the column.
#   seqreward sweep experiments/metaworld-aligned-nearest.yaml --out results/metaworld-aligned/nearest --workers 2
description: Meta-World, aligned demos - the nearest-frame reward on 2 tasks x 3 seeds
env: metaworld
tasks: [button-press, door-close]
rewards: [nearest]
seeds: [0, 1, 2]
steps: 150000
algo: crossq
misalign: none
tau_reward: 0.1
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
