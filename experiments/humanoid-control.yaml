# Issue 24, part 1: the standing control at the six-task sweep's budget. The env's stability
# reward alone (`reward: none`: every sequence reward is 0), through the same CrossQ training and
# the same evaluation as results/humanoid-cpu. It says what the learner does before any sequence
# reward is added: the fraction of steps standing, whether episodes end standing, and the ordered
# success a policy gets without being told the task (beside the still-standing floor).
# The training does not depend on the task (only the evaluation does), so the two tasks' runs of
# one seed should train the same policy: their standing numbers must agree.
#   seqreward sweep experiments/humanoid-control.yaml --out results/humanoid-control --workers 2
#   seqreward report results/humanoid-control
description: Humanoid standing control - stability reward alone, CrossQ (critic 256), 100k steps
env: humanoid
tasks: [left-arm-up, both-arms-out]
rewards: [none]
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
