# Issue 24, parts 1-2: the six-task sweep's setting (experiments/humanoid-cpu.yaml) at five times
# its budget, on its worst and best SDTW+ tasks, with the standing control (`none`: the stability
# reward alone) beside the three rewards: 2 tasks x 4 rewards x 3 seeds = 24 runs.
# Cost: ~27 minutes a run with two side by side on 2 cores, about 5.4 hours with 2 workers.
# Records (config.json, summary.json, metrics.csv) are committed as runs finish; the same command
# skips finished runs and resumes a run from its last checkpoint (every 20k steps).
# Evaluation as at 100k: 8 deterministic episodes every 20k steps, 8 from varied starts, 4 late
# evaluations over the last 20k steps (480k-496k).
#   seqreward sweep experiments/humanoid-500k.yaml --out results/humanoid-500k --workers 2
#   seqreward report results/humanoid-500k
description: Humanoid at 5x the budget - CrossQ (critic 256), state distance, 500k steps
env: humanoid
tasks: [left-arm-up, both-arms-out]
rewards: [none, sdtw+, dtw+, ot]
seeds: [9, 1, 2]
steps: 500000
algo: crossq
crossq_critic_width: 256
distance: state
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
