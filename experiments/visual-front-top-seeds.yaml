# Three more seeds (3, 4, 5) of visual-front-top.yaml's SDTW+ (eq. 5) and OT cells, the two its
# claim compares: with 3 seeds per cell P(SDTW+ > OT) was 0.44 [0.14, 0.83], too wide to say
# either way. The sweep writes into a folder inside visual-front-top's, so that
# `seqreward report results/visual-front-top` pools all six seeds of each cell (RoboCLIP-style
# keeps its three); its own report covers the new seeds alone.
#   seqreward sweep experiments/visual-front-top-seeds.yaml \
#       --out results/visual-front-top/seeds-3-5 --workers 2
#   seqreward report results/visual-front-top
description: Humanoid from two-view video, seeds 3-5 of SDTW+ and OT - CrossQ (critic 256), 200k steps
env: humanoid
tasks: [left-arm-out, left-arm-up]
rewards: [sdtw+, ot]
seeds: [3, 4, 5]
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
