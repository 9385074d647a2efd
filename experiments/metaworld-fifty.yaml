# Issue 45's prospective test: eight Meta-World tasks no earlier run touched, each from ORCA's
# random `fast` misalignment (3 sections, misalign seed 0; ORCA's `medium` indices exist only for
# its ten tasks). ORCA, SDTW+ and TemporalOT at the values `train metaworld --reward R` takes
# (TUNED_REWARD_DEFAULTS: ORCA tau 0.3, SDTW+ gamma 0.1, TemporalOT eps 0.03, not the
# comparison's 0.01, which the diagnosis flags order-blind), the rows the predictions scored,
# and the task's own reward (`env`, the learner's ceiling),
# seeds 0-1, at the comparison's budget: CrossQ, 150k agent steps, 0.125 updates per agent step
# (18.7k updates). 0.125 because the learner-budget study (issue 44) had not decided when these
# runs started, and because the shipped calibration holds for that budget.
# The predictions they test (docs/diagnosis/predictions-fifty.csv) were committed first.
# The recommended rewards that are none of these run from experiments/metaworld-fifty-auto.yaml.
#   seqreward sweep experiments/metaworld-fifty.yaml --out results/metaworld-fifty --workers 2
#   python scripts/predict-fifty.py score
description: Meta-World prospective test - 8 new tasks x 4 rewards x 2 seeds, fast misalignment
env: metaworld
tasks: [button-press-wall, coffee-button, disassemble, door-unlock,
        faucet-open, peg-unplug-side, pick-place, plate-slide]
rewards: [orca, sdtw+, temporal-ot, env]
seeds: [0, 1]
steps: 150000
misalign: fast
sections: 3
misalign_seed: 0
updates_per_step: 0.125
algo: crossq
tau_reward: 0.1
per_reward:
  orca: {tau_reward: 0.3}
  sdtw+: {reward_options: {gamma: 0.1}}
  temporal-ot: {reward_options: {eps: 0.03}}
eval_every: 10000
eval_episodes: 10
late_evals: 2
cpus_per_run: 1
threads: 1
