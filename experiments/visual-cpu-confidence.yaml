# Issue 12 part 3: visual SDTW+ with the release's uncertainty rule (each step's reward times the
# encoder's confidence, after matching), 3 seeds, otherwise as visual-cpu.yaml: left-arm-out (the
# issue's), then left-arm-up, added after left-arm-out reached >= 0.9 on 2 of 3 seeds.
#   seqreward sweep experiments/visual-cpu-confidence.yaml --out results/visual-cpu-confidence
description: Humanoid from video - confidence-weighted SDTW+, CrossQ (critic 256), 200k steps
env: humanoid
tasks: [left-arm-out, left-arm-up]
rewards: [sdtw+]
seeds: [9, 1, 2]
steps: 200000
algo: crossq
crossq_critic_width: 256
distance: visual
encoder: front  # v3, the default encoder when these runs were made (their records said null)
uncertainty: reward
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
