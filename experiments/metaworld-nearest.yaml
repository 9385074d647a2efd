# Issue 36: the nearest-frame baseline ("Is Optimal Transport Necessary for Inverse
# Reinforcement Learning?", arXiv 2506.06793) beside the alignments, on the first four tasks of
# experiments/metaworld-cpu.yaml with exactly its settings: misaligned demos, CrossQ, 150k steps,
# 3 seeds. Its temperature from its tuning (experiments/metaworld-tuning-nearest.yaml: all three
# values tie at 0 success steps, so the default tau_reward 0.1 stays, the rule OT and DTW went by;
# docs/metaworld/tuning.csv). Into a folder of its own, beside the comparison's: nested in it,
# the comparison's report would find these runs and keep only the four tasks every reward ran
# for its IQM and P(SDTW+ > method) (its runs were first written under
# results/metaworld-cpu/nearest, their config.json's argv says so, and moved here).
#   seqreward sweep experiments/metaworld-nearest.yaml --out results/metaworld-nearest --workers 2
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
