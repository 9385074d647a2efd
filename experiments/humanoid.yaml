# The paper's humanoid experiment (Figs. 7 and 8): 6 tasks x 6 rewards x 8 seeds, 2M SAC steps.
# 288 runs; at ~180 env steps/s on one core each run takes about 3 hours: a job for a cluster.
#   ray start --head ... (on the cluster), then from a node that shares the output directory:
#   seqreward sweep experiments/humanoid.yaml --out runs/sweep-humanoid --backend ray --address auto
#   seqreward report runs/sweep-humanoid
# Stop it at any time; the same command resumes every run from its last checkpoint (every 20k steps).
description: Humanoid sequence following, state distance, SAC (REFERENCE-FACTS settings)
env: humanoid
tasks: [left-arm-out, right-arm-out, left-arm-up, right-arm-up, both-arms-out, both-arms-down]
rewards: [sdtw+, sdtw, dtw+, dtw, ot, temporal-ot]   # swap temporal-ot for orca to compare ORCA
seeds: [0, 1, 2, 3, 4, 5, 6, 7]
steps: 2000000
algo: sac
# One run is one process: 8 MuJoCo envs and the SAC update, on one thread.
cpus_per_run: 1
gpus_per_run: 0
threads: 1
eval_every: 20000
checkpoint_every: 20000
