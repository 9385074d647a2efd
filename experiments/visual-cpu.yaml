# Issue 12 part 3, learning from video on 2 CPU cores: left-arm-out and left-arm-up x {visual
# SDTW+ (eq. 5 uncertainty), visual OT, RoboCLIP-style} x 3 seeds = 18 runs, CrossQ (critic 256),
# 200k steps, the shipped encoder (v3). A pixel run renders and encodes every frame; with the
# one-quad floor (commit cbcbdc5) a run does ~275 env steps/s with two side by side, ~12 min a
# run: about 2 hours for the sweep with 2 workers. The first run (SDTW+, left-arm-out, seed 9),
# the first 140k steps of OT seed 9 and the first 40k of RoboCLIP seed 9 rendered MuJoCo's
# 0.125 m floor grid at ~180 env steps/s; its frames differ from the one-quad floor's by at most
# 1/255 on 0.02% of the pixels.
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
encoder: front  # v3, the default encoder when these runs were made (their records said null)
uncertainty: distance
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
