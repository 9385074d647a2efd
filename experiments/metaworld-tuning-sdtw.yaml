# Issue 23: SDTW+'s own temperature, soft-DTW's gamma, on the tuning folder's task, demo and seed.
# The paper's gamma = 5 was set for its costs (humanoid poses, nav path lengths of 1-6); the
# Meta-World cost is in metres (0.01-0.4 between frames), at which gamma = 5 smooths the
# alignment into one that no longer depends on the learner: `seqreward audit metaworld` shows
# SDTW+ then pays a hand that never moves more than the scripted expert, and gamma <= 0.1 puts the
# expert first (docs/RESULTS.md). So SDTW+'s three tuning runs are three values of gamma, its
# exp temperature at the default 0.1; its tau_reward runs (metaworld-tuning.yaml, at gamma 5) are
# kept as the evidence that the exp temperature alone does not fix it.
# Cost: 3 runs of 100k steps, ~6 minutes each with two side by side.
#   seqreward sweep experiments/metaworld-tuning-sdtw.yaml --out results/metaworld-tuning/sdtw+-gamma --workers 2
#   seqreward report results/metaworld-tuning
description: Meta-World tuning - SDTW+'s soft-DTW gamma on button-press (misaligned), seed 0
env: metaworld
tasks: [button-press]
rewards: [sdtw+]
seeds: [0]
steps: 100000
algo: crossq
grid:
  reward_options: [{gamma: 0.01}, {gamma: 0.1}, {gamma: 1.0}]
misalign: medium
eval_every: 10000
eval_episodes: 10
cpus_per_run: 1
threads: 1
