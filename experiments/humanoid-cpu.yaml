# A humanoid sweep sized for a 2-core machine: CrossQ with a 256-wide critic (about 260 env steps/s
# alone, ~7 minutes per 100k-step run; two at a time ~10-12 minutes each), 2 tasks x 3 rewards
# x 2 seeds = 12 runs, about 1 hour 15 minutes with 2 workers.
#   seqreward sweep experiments/humanoid-cpu.yaml --out runs/sweep-humanoid-cpu
#   seqreward report runs/sweep-humanoid-cpu
description: Humanoid on 2 CPU cores - CrossQ (critic 256), 100k steps
env: humanoid
tasks: [left-arm-out, left-arm-up]
rewards: [sdtw+, ot, dtw+]
seeds: [9, 1]
steps: 100000
algo: crossq
crossq_critic_width: 256
cpus_per_run: 1
threads: 1
