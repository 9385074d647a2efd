# The paper's Figure 6: PPO on 2D-Navigation, both demos x all seven rewards x 5 seeds, 100k steps.
#   seqreward sweep experiments/nav.yaml --out runs/sweep-nav   (70 runs; ~45 s each on one core,
#   about 26 minutes with 2 workers)
#   seqreward report runs/sweep-nav
description: Figure 6 - PPO on 2D-Navigation, constant- and variable-pace demos
env: nav
tasks: [constant-pace, variable-pace]
rewards: [ot, dtw, sdtw, dtw+, sdtw+, temporal-ot, orca]
seeds: [9, 1, 2, 3, 4]
steps: 100000
# Any NavConfig field passes through; these are the paper's settings (the defaults), spelled out.
episode_length: 8
n_envs: 8
learning_rate: 0.00025
ent_coef: 0.25
transform: linear
