# The paper's humanoid experiment (Figs. 7 and 8): 6 tasks x 6 rewards x 8 seeds, 2M SAC steps.
# 288 runs; from pixels ~120 env steps/s on one core, about 4.5 hours a run: a job for a cluster.
#   ray start --head ... (on the cluster), then from a node that shares the output directory:
#   seqreward sweep experiments/humanoid.yaml --out runs/sweep-humanoid --backend ray --address auto
#   seqreward report runs/sweep-humanoid
# Stop it at any time; the same command resumes every run from its last checkpoint (every 20k steps).
description: Humanoid sequence following from video (visual distance), SAC (REFERENCE-FACTS settings)
env: humanoid
tasks: [left-arm-out, right-arm-out, left-arm-up, right-arm-up, both-arms-out, both-arms-down]
rewards: [sdtw+, sdtw, dtw+, dtw, ot, roboclip]   # the paper's six; add temporal-ot, orca
# The paper's Figs. 7-8 reward from video: frames through the shipped encoder (or encoder: DIR).
distance: visual
uncertainty: distance
seeds: [0, 1, 2, 3, 4, 5, 6, 7]
steps: 2000000
algo: sac
# One run is one process: 8 MuJoCo envs and the SAC update, on one thread.
cpus_per_run: 1
gpus_per_run: 0   # with GPUs: gpus_per_run: 0.25 and device: cuda (SAC's networks)
threads: 1
eval_every: 20000
checkpoint_every: 20000
