# The paper's Figure 6 over ten seeds: PPO on 2D-Navigation, both demos x all seven rewards,
# 100k steps, this project's defaults (one-hot cell + time-step observation, the paper's Table 1
# PPO settings otherwise). 140 runs, ~45 s each alone on one core: about 1 hour with 2 workers.
#   seqreward sweep experiments/nav.yaml --out results/nav --workers 2
#   seqreward report results/nav
# The small records (config.json, summary.json, metrics.csv) are tracked under results/nav/.
description: Figure 6 over ten seeds - PPO on 2D-Navigation, constant- and variable-pace demos
env: nav
tasks: [constant-pace, variable-pace]
rewards: [ot, dtw, sdtw, dtw+, sdtw+, temporal-ot, orca]
seeds: [9, 1, 2, 3, 4, 5, 6, 7, 8, 10]
steps: 100000
# Any NavConfig field passes through; these are the defaults, spelled out.
observation: onehot
episode_length: 8
n_envs: 8
learning_rate: 0.00025
ent_coef: 0.25
transform: linear
