# Issue 23: ORCA's plotted "ORCA" (TemporalOT pretraining, then ORCA; the release: 500k + 500k),
# the same tasks, seeds and budget as experiments/metaworld-cpu.yaml, the switch at half of it
# (75,096 = 149 rollouts of 8 envs x 63 steps). Its own --out: its run directories are named
# like the comparison's ORCA (no pretraining) runs, and its config.json tells them apart.
#   seqreward sweep experiments/metaworld-orca-tot.yaml --out results/metaworld-orca-tot --workers 2
description: Meta-World ORCA+TOT - 4 tasks x 3 seeds, TemporalOT then ORCA, misaligned demos
env: metaworld
tasks: [button-press, door-close, window-open, door-lock]
rewards: [orca]
seeds: [0, 1, 2]
steps: 150000
pretrain_reward: temporal-ot
pretrain_steps: 75096
algo: crossq
misalign: medium
tau_reward: 0.1
# ORCA at its tuned tau (docs/metaworld/tuning.csv); TemporalOT pretrains at its tuned (default) eps
per_reward:
  orca: {tau_reward: 0.3}
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
