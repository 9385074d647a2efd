# Issue 12 part 3, learning from video on 2 CPU cores: left-arm-out and left-arm-up x {visual
# SDTW+ (eq. 5 uncertainty), visual OT, RoboCLIP-style} x 3 seeds = 18 runs, CrossQ (critic 256),
# 200k steps, the shipped encoder. A pixel run renders and encodes every frame (~343 env steps/s
# alone for stepping, rendering and encoding; with the CrossQ update ~150-200), so a run takes
# ~20-25 minutes alone: about 4 hours with 2 workers. Not run yet.
#   seqreward sweep experiments/visual-cpu.yaml --out results/visual-cpu --workers 2
#   seqreward report results/visual-cpu
# The confidence-weighted SDTW+ (left-arm-out only) is experiments/visual-cpu-confidence.yaml.
description: Humanoid from video on 2 CPU cores - CrossQ (critic 256), visual distance, 200k steps
env: humanoid
tasks: [left-arm-out, left-arm-up]
rewards: [sdtw+, ot, roboclip]
seeds: [9, 1, 2]
steps: 200000
algo: crossq
crossq_critic_width: 256
distance: visual
uncertainty: distance
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
