# The paper's six-task humanoid comparison (Figs. 7-8) sized for a 2-core machine: CrossQ with a
# 256-wide critic, state distance, 100k steps, 6 tasks x 4 rewards x 3 seeds = 72 runs.
# Cost (measured, results/humanoid-cpu/summary.csv): a 100k-step run took 5.4 minutes on average
# with two side by side on 2 cores (~310 env steps/s each), so the sweep takes about 3.3 hours
# with 2 workers on an idle machine; on a Ray cluster of N cores (cpus_per_run 1) about
# 5 minutes x ceil(72 / N).
# Evaluation: the paper's 8 deterministic episodes every 20k steps (the headline), 8 more from
# varied initial states (reset noise 0.1, fixed seeds), and 4 extra evaluations over the last
# 20k steps so the mean of the last three evaluations averages nearby policies (~2-3% of a run).
#   seqreward sweep experiments/humanoid-cpu.yaml --out results/humanoid-cpu --workers 2
#   seqreward report results/humanoid-cpu
# Small records (config.json, summary.json, metrics.csv, sweep.json) are tracked by git under
# results/; models, checkpoints, replay buffers, TensorBoard events and GIF/npy files are not.
# Rerunning the sweep skips every run whose summary.json is there and resumes a run with a
# checkpoint from it.
description: Humanoid on 2 CPU cores - six tasks, CrossQ (critic 256), state distance, 100k steps
env: humanoid
tasks: [left-arm-up, right-arm-up, left-arm-out, right-arm-out, both-arms-out, both-arms-down]
rewards: [sdtw+, sdtw, dtw+, ot]
seeds: [9, 1, 2]
steps: 100000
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
