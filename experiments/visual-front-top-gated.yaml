# The test of the lead in the README's "Why SDTW+ is behind OT on left-arm-up with v4": the
# paper's progress bonus keeps paying what was earned after the learner falls (41% of the
# inspected SDTW+ seed 2's return came after step 80, on the floor). Here the bonus is gated
# (`bonus_gate`: scaled by the share r[t] / max_{s <= t} r[s] of its best match a step still
# holds, so it fades after a fall; this gives up Proposition 1, tested) on left-arm-up, the
# task where SDTW+ trailed OT, with the seeds that were inspected, otherwise as
# visual-front-top.yaml's SDTW+ cell. 3 runs, ~16 min each two side by side.
#   seqreward sweep experiments/visual-front-top-gated.yaml --out results/visual-front-top-gated --workers 2
#   seqreward report results/visual-front-top-gated
description: Humanoid from two-view video - SDTW+ with the gated bonus, CrossQ (critic 256), 200k steps
env: humanoid
tasks: [left-arm-up]
rewards: [sdtw+]
seeds: [9, 1, 2]
steps: 200000
algo: crossq
crossq_critic_width: 256
distance: visual
encoder: front+top
uncertainty: distance
reward_options: {bonus_gate: true}
eval_every: 20000
eval_episodes: 8
eval_varied_episodes: 8
eval_varied_noise: 0.1
late_evals: 4
cpus_per_run: 1
threads: 1
