# Issue 23: the same small tuning budget for every reward, spent before the sweep: the exp
# transform's temperature (tau_reward; the cost is in metres) on one task and seed, with ORCA's
# misaligned button-press demo. TemporalOT's reward has no exp transform: its three runs tune
# Sinkhorn's eps instead (experiments/metaworld-tuning-tot.yaml, into this folder). The best
# value per reward (final success steps, then the last-3 mean) goes into
# experiments/metaworld-cpu.yaml.
# Cost: 12 runs of 100k steps, ~6-8 minutes each with two side by side: about 45 minutes.
#   seqreward sweep experiments/metaworld-tuning.yaml --out results/metaworld-tuning --workers 2
#   seqreward report results/metaworld-tuning
description: Meta-World tuning - tau_reward per reward on button-press (misaligned), seed 0
env: metaworld
tasks: [button-press]
rewards: [sdtw+, orca, ot, dtw]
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
