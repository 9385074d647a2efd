# Issue 23: the budget pilot. Two easy tasks, SDTW+ and ORCA, one seed, 300k steps, evaluated
# every 10k: where the curves flatten sets the sweep's budget (experiments/metaworld-cpu.yaml).
# Cost: 4 runs of 300k steps, ~17 minutes each with two side by side: about 35 minutes.
#   seqreward sweep experiments/metaworld-pilot.yaml --out results/metaworld-pilot --workers 2
#   seqreward report results/metaworld-pilot
description: Meta-World budget pilot - button-press and door-close, sdtw+ and orca, 300k steps
env: metaworld
tasks: [button-press, door-close]
rewards: [sdtw+, orca]
seeds: [0]
steps: 300000
algo: crossq
misalign: medium
# each reward at its tuned value (docs/metaworld/tuning.csv)
per_reward:
  orca: {tau_reward: 0.3}
  sdtw+: {reward_options: {gamma: 0.1}}
eval_every: 10000
eval_episodes: 10
cpus_per_run: 1
threads: 1
