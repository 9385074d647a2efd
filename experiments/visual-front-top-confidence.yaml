# Issue 12 part 3 on the two-view encoder (v4, `front+top`): visual SDTW+ with the release's
# uncertainty rule (each step's reward times the encoder's confidence, after matching) on
# left-arm-out, the issue's task for it, 3 seeds, otherwise as visual-front-top.yaml, so it
# compares with that sweep's eq. 5 row and with visual-cpu-confidence.yaml's one-view (v3) runs.
#   seqreward sweep experiments/visual-front-top-confidence.yaml \
#       --out results/visual-front-top-confidence --workers 2
#   seqreward report results/visual-front-top-confidence
description: Humanoid from two-view video - confidence-weighted SDTW+, CrossQ (critic 256), 200k steps
env: humanoid
tasks: [left-arm-out]
rewards: [sdtw+]
seeds: [9, 1, 2]
steps: 200000
algo: crossq
crossq_critic_width: 256
distance: visual
encoder: front+top
uncertainty: reward
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
