# Issue 23: TemporalOT's share of the tuning budget of experiments/metaworld-tuning.yaml. Its
# release's reward has no exp transform, so its temperature is Sinkhorn's entropic eps (the
# plan's sharpness against a cost in metres here, not the release's cosine cost): three values
# around the default 0.01, on the same task, demo and seed. Written inside the tuning folder,
# so one report covers all five rewards.
# Cost: 3 runs of 100k steps, ~6-8 minutes each with two side by side.
#   seqreward sweep experiments/metaworld-tuning-tot.yaml --out results/metaworld-tuning/temporal-ot --workers 2
#   seqreward report results/metaworld-tuning
description: Meta-World tuning - TemporalOT's entropic eps on button-press (misaligned), seed 0
env: metaworld
tasks: [button-press]
rewards: [temporal-ot]
seeds: [0]
steps: 100000
algo: crossq
grid:
  reward_options: [{eps: 0.003}, {eps: 0.01}, {eps: 0.03}]
misalign: medium
eval_every: 10000
eval_episodes: 10
cpus_per_run: 1
threads: 1
