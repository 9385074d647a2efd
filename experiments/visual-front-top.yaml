# Issue 12 part 3 again, on the two-view encoder (v4, `front+top`: the release's front camera and
# a top camera side by side, which sees the depth one frontal frame cannot): left-arm-out and
# left-arm-up x {visual SDTW+ (eq. 5 uncertainty), visual OT, RoboCLIP-style} x 3 seeds = 18
# runs, otherwise as visual-cpu.yaml (CrossQ, critic 256, 200k steps), so each cell compares
# with that sweep's single-view (v3) one. A run renders and encodes two views a frame, ~16 min
# with two side by side. The SDTW+ and OT runs came first (session 6, 12 runs in 1 h 40 min);
# RoboCLIP-style was added to the file after them: the same command trains its 6 runs.
#   seqreward sweep experiments/visual-front-top.yaml --out results/visual-front-top --workers 2
#   seqreward report results/visual-front-top
description: Humanoid from two-view video on 2 CPU cores - CrossQ (critic 256), encoder front+top, 200k steps
env: humanoid
tasks: [left-arm-out, left-arm-up]
rewards: [sdtw+, ot, roboclip]
seeds: [9, 1, 2]
steps: 200000
algo: crossq
crossq_critic_width: 256
distance: visual
encoder: front+top
uncertainty: distance
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
