# Issue 23, after the aligned sweep (experiments/metaworld-aligned.yaml): a sensitivity check of
# ORCA alone, not part of the equal-budget comparison. ORCA's tau 0.3 was tuned on the 18-frame
# misaligned demo; on the 63-frame aligned demo its coverage product leaves a random episode's
# return at 1.7e-22 (button-press), below the first-episode scaling's 1e-5 guard, so the learner
# is paid ~nothing (docs/metaworld/audit-aligned-orca-tau-button-press: at tau 1 the random
# return is 1e-6, at tau 3 0.10, the expert's 6.9). The same setting at tau 1 and 3.
# Cost: 12 runs of 150k steps, ~8 minutes each with two side by side: about 50 minutes.
#   seqreward sweep experiments/metaworld-aligned-orca-tau.yaml --out results/metaworld-aligned-orca-tau --workers 2
#   seqreward report results/metaworld-aligned-orca-tau
description: Meta-World, aligned demos - ORCA at tau 1 and 3, button-press and door-close, 3 seeds
env: metaworld
tasks: [button-press, door-close]
rewards: [orca]
seeds: [0, 1, 2]
steps: 150000
algo: crossq
misalign: none
grid:
  tau_reward: [1.0, 3.0]
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
