# The nearest-frame baseline's tuning, the same budget and rule as every other reward's
# (experiments/metaworld-tuning.yaml): the exp transform's temperature on one task and seed,
# ORCA's misaligned button-press demo. The best value (final success steps, then the last-3
# mean) goes into the nearest-frame comparison's sweep file.
#   seqreward sweep experiments/metaworld-tuning-nearest.yaml --out results/metaworld-tuning/nearest --workers 2
# (into the tuning folder, beside the other rewards': docs/metaworld/tuning.csv reads them all)
description: Meta-World tuning - tau_reward of the nearest-frame reward on button-press (misaligned), seed 0
env: metaworld
tasks: [button-press]
rewards: [nearest]
seeds: [0]
steps: 100000
algo: crossq
grid:
  tau_reward: [0.03, 0.1, 0.3]
misalign: medium
eval_every: 10000
eval_episodes: 10
cpus_per_run: 1
threads: 1
