# Issue 23: ORCA's own learner (DrQ-v2's DDPG on the state, the release's settings) for the
# first SDTW+ result beside ORCA's: button-press x SDTW+ and ORCA x 3 seeds at ORCA's 1M steps.
# One env, an update every other step (32 per 63-step episode), 3-step returns, discount 0.9,
# twin critics of 1024 behind a 50-wide LayerNorm trunk, exploration std 0.4 -> 0, target
# noise 0.1 clipped at 0.3, 2,000 random steps (SB3 starts the updates there too; the release
# starts them at step 500). Still this project's variant: a state distance, not ResNet50
# features. Too slow for 2 CPU cores (docs/RESULTS.md, Meta-World: the measured update rate);
# on a GPU machine add `device: cuda`.
#   seqreward sweep experiments/metaworld-orca-learner.yaml --out results/metaworld-orca-learner
description: Meta-World with ORCA's learner (DDPG) - button-press x SDTW+ and ORCA x 3 seeds, 1M
env: metaworld
tasks: [button-press]
rewards: [sdtw+, orca]
seeds: [0, 1, 2]
steps: 1000000
algo: ddpg
misalign: medium
n_envs: 1
updates_per_step: 0.5   # 32 per 63-step episode: an update every other step
learning_rate: 0.0001
batch_size: 512
buffer_size: 150000
gamma: 0.9
n_step_returns: 3
net_arch: [1024, 1024]
trunk_width: 50
tau: 0.005
target_noise: 0.1
target_noise_clip: 0.3
exploration_noise: 0.4
exploration_noise_final: 0.0
learning_starts: 2000
tau_reward: 0.1
eval_every: 10000
eval_episodes: 10
threads: 1
