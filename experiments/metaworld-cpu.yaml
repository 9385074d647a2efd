# ORCA's misaligned-demonstration comparison on Meta-World, with an SDTW+ column: ORCA's ten
# tasks x five rewards x 3 seeds = 150 runs (the first four tasks were run first; the six
# others after their predictions, docs/diagnosis/predictions-metaworld.csv, were committed).
# This project's variant of the release's setting: a state distance (hand and object
# positions) instead of ResNet50 features of renders, CrossQ (critic 256, one update per vector
# step) instead of DrQ-v2's DDPG, a CPU budget instead of 1M steps.
# steps come from the pilot (results/metaworld-pilot: ORCA flattens by 50-70k on both tasks,
# SDTW+ gains nothing from 100k to 300k): 150k, about twice ORCA's time to learn; each reward's
# temperature from the tuning (results/metaworld-tuning, per_reward below).
# Cost: 240 env steps/s with two side by side, ~10.5 minutes a run (88-step tasks a little more).
#   seqreward sweep experiments/metaworld-cpu.yaml --out results/metaworld-cpu --workers 2
#   seqreward report results/metaworld-cpu
description: Meta-World on 2 CPU cores - 10 tasks x 5 rewards x 3 seeds, misaligned demos, CrossQ
env: metaworld
tasks: [button-press, door-close, window-open, door-lock,
        door-open, lever-pull, hand-insert, push, basketball, stick-push]
rewards: [sdtw+, orca, temporal-ot, ot, dtw]
seeds: [0, 1, 2]
steps: 150000
algo: crossq
misalign: medium
tau_reward: 0.1
# Each reward's tuned value (docs/metaworld/tuning.csv, from results/metaworld-tuning; the test
# suite checks they agree): ORCA tau 0.3, SDTW+ soft-DTW gamma 0.1, TemporalOT eps 0.01, OT and
# DTW the default tau 0.1.
per_reward:
  orca: {tau_reward: 0.3}
  sdtw+: {reward_options: {gamma: 0.1}}
  temporal-ot: {reward_options: {eps: 0.01}}
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
