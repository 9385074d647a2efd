# The repository's derived results tables: what each CSV under docs/ is built from.
#
# scripts/render-results.py reads this file, writes every derived CSV below whose records exist
# (results/<sweep>/ written by `seqreward sweep` + `seqreward report`, run records and encoder
# evaluations copied under docs/), then rewrites every marked table in `pages` from its CSV;
# `--check` only compares and exits 1 when a CSV or a table is stale.
#
# One entry per derived CSV (path relative to the repository root):
#   rows:  a row builder of results_tables.BUILDERS (scripts/results_tables/; the functions'
#          docstrings say their arguments; paths are relative to the repository root)
#   ...    its arguments: the sweep or records it reads, scores, labels, published numbers.
# A new experiment's table is a new entry here (and a marker in a page), no code change:
#
#   docs/humanoid/my_sweep_success.csv:
#     rows: tasks-by-method
#     sweep: results/my-sweep
#     score: final_success
#     iqm_label: "**IQM** over tasks x seeds"

# Markdown files whose `<!-- results-table: ... -->` tables are rendered (globs).
pages:
  - README.md
  - docs/*.md

# The paper's numbers beside our tables (Fig. 7: IQM of final success, six tasks, 8 seeds,
# SAC 2M steps, visual distance: SDTW+ 91.7%, "outperforming OT by 56.2%"; the other methods'
# values are only drawn).
paper:
  fig7: &fig7
    label: paper, Fig. 7 (IQM)
    values: {sdtw+: "0.917", ot: "0.355"}
    otherwise: below SDTW+

tables:
  docs/humanoid_runs/runs.csv:
    rows: run-records
    records: docs/humanoid_runs

  docs/nav/ten_seeds.csv:
    # Figure 6 over seeds; the soft optimum is the greedy soft-optimal path at the sweep's ent_coef
    rows: methods-by-task
    sweep: results/nav
    score: final_success
    soft_optimum: docs/nav/audit-{task}/soft_optimal.csv
    iqm_column: IQM, both demos [95% CI]

  docs/visual/from_video.csv:
    # single runs (left-arm-out, CrossQ with a 256-wide critic, seed 9): record -> row label
    rows: record-curves
    records: docs/humanoid_runs
    label: distance
    every: 20000
    until: 200000
    within: 1000  # evaluations land at the first rollout boundary past each 20k
    runs:
      left-arm-out_sdtw+_crossq256-seed9: state
      left-arm-out_sdtw+-visual_crossq256-seed9: visual (eq. 5)
      left-arm-out_sdtw+-visual-confidence_crossq256-seed9: visual (confidence x reward)
      left-arm-out_roboclip-visual_crossq256-seed9: visual, RoboCLIP-style

  docs/humanoid/six_tasks_success.csv:
    rows: tasks-by-method
    sweep: results/humanoid-cpu
    score: final_success
    iqm_label: "**IQM** over tasks x seeds"
    paper: *fig7

  docs/humanoid/six_tasks_standing.csv:
    # no paper row: the paper has no standing-aware score
    rows: tasks-by-method
    sweep: results/humanoid-cpu
    score: final_standing_success
    iqm_label: "**IQM** over tasks x seeds"

  docs/humanoid/six_tasks_claims.csv:
    # The paper's humanoid claims (Sec. 4.3, Figs. 7-8) checked one by one on the sweep.
    rows: claims
    sweep: results/humanoid-cpu
    seeds_column: seeds per task
    claims:
      - check: highest-iqm
        claim: SDTW+ has the highest IQM success (Fig. 7)
        paper: SDTW+ 0.917, highest of six methods
      - check: iqm-gap
        method: ot
        claim: SDTW+ beats OT by 56.2 points (Fig. 7)
        paper: 0.917 - 0.355 = 0.562
      - check: best-per-task
        # Sec. 4.3, Fig. 8: SDTW+ best on four tasks, "slightly worse than DTW+" on the arm-up ones
        claim: "{task}: {best} best (Fig. 8)"
        paper: "best: {best}"
        best:
          both-arms-out: sdtw+
          both-arms-down: sdtw+
          left-arm-out: sdtw+
          right-arm-out: sdtw+
          left-arm-up: dtw+
          right-arm-up: dtw+
      - check: degrades
        # degrades: the seed-mean learning curve ends at least `drop` below its peak
        claim: DTW+ degrades during training on 4/6 tasks (Fig. 8)
        paper: DTW+ on 4/6
        method: dtw+
        at_least: 4
        drop: 0.1
      - check: most-stable
        claim: SDTW+ trains more stably than the baselines (Sec. 4.3)
        paper: qualitative (Fig. 8 curves)

  docs/humanoid/six_tasks_budget.csv:
    rows: seed-budget
    sweep: results/humanoid-cpu

  docs/visual/from_video_sweep.csv:
    # Learning from video over tasks x seeds beside the state distance: only the first sweep's
    # tasks, and from the state sweep only SDTW+ (same algorithm and seeds). `budget`: the state
    # sweep's steps; `goal`: the last-3 bar of issue 12.
    rows: sweep-cells
    budget: 100000
    goal: 0.9
    sweeps:
      - sweep: results/visual-cpu
        label: visual
        names: {roboclip: roboclip}  # a video reward: only another encoder needs naming
      - sweep: results/visual-cpu-confidence
        label: visual, confidence x reward
      - sweep: results/visual-front-top
        label: visual, front+top encoder
        names: {roboclip: roboclip (front+top encoder)}
      - sweep: results/visual-front-top-confidence
        label: visual, front+top encoder, confidence x reward
      - sweep: results/visual-front-top-gated
        label: visual, front+top encoder, gated bonus
      - sweep: results/humanoid-cpu
        label: state
        methods: [sdtw+]

  docs/visual/from_video_claims.csv: &video_claims
    # The paper's claims about learning from video (its Figs. 7-8 use the visual distance), then
    # issue 12's goal on its three seeds (later seeds are counted beside it).
    rows: claims
    sweep: results/visual-cpu
    claims:
      - check: beats
        method: ot
        claim: SDTW+ beats OT, from video (Fig. 7)
        paper: 0.917 against 0.355
      - check: lowest
        method: roboclip
        claim: RoboCLIP has the worst performance (Sec. 4.3)
        paper: lowest of six methods
      - check: leads-per-task
        claim: "{task}: SDTW+ above the other methods run here (Fig. 8)"
        paper:
          left-arm-out: SDTW+ best of all methods
          left-arm-up: SDTW+ second, slightly behind DTW+ (not run here)
      - check: seed-goal
        claim: "issue 12: visual SDTW+ last-3 success >= 0.9 on >= 2 of 3 left-arm-out seeds"
        task: left-arm-out
        score: last3_success
        score_label: last-3
        at_least: 0.9
        seeds: [9, 1, 2]
        needed: 2

  docs/visual/from_video_claims_front_top.csv:
    <<: *video_claims
    sweep: results/visual-front-top

  docs/visual/from_video_budget_front_top.csv:
    rows: seed-budget
    sweep: results/visual-front-top

  docs/visual/inspect_returns.csv:
    # the SDTW+ return of each final policy's last rollout through the visual and the state
    # distance (`seqreward inspect`, per-step rewards copied to docs/visual/inspect/)
    rows: inspect-returns
    sweep: results/visual-cpu
    inspect: docs/visual/inspect
    task: left-arm-out
    methods: [sdtw+]

  docs/visual/inspect_returns_front_top.csv:
    rows: inspect-returns
    sweep: results/visual-front-top
    inspect: docs/visual/inspect
    task: left-arm-up
    methods: [sdtw+, ot]
    prefix: front-top_

  docs/visual/encoders.csv:
    # `seqreward encoder eval --out` JSONs and training metrics.csv copied to docs/visual/: what
    # each row is; the numbers come from the files
    rows: encoder-evals
    folder: docs/visual
    encoders:
      - encoder: cnn, first shipped (128 px, full view, reflective; crop 0.75 -> 64)
        trained on: "seed 0, 9k frames: 3 kinds"
        evaluated on: test split of its dataset
        eval: eval_cnn64.json
        metrics: metrics_cnn64.csv
        training: 2 threads
      - encoder: resnet18, no pretraining (same frames)
        trained on: "seed 0, 9k frames: 3 kinds"
        evaluated on: test split of its dataset
        eval: eval_resnet18_64.json
        metrics: metrics_resnet18_64.csv
        training: 3 + 1 epochs, shared CPU
      - encoder: cnn, first shipped
        trained on: "seed 0, 9k frames: 3 kinds"
        evaluated on: fresh set, seed 31 (postures included)
        eval: eval_cnn64_first_heldout_s31.json
      - encoder: cnn v2 (64 px, view 0.75, fast scene; --shift 3 --arm-weight 3)
        trained on: "seed 7, 20k frames: 4 kinds"
        evaluated on: test split of its dataset
        eval: eval_cnn64_v2.json
        metrics: metrics_cnn64_v2.csv
        training: 1 thread
      - encoder: cnn v2
        trained on: "seed 7, 20k frames: 4 kinds"
        evaluated on: fresh set, seed 31 (same poses as above)
        eval: eval_cnn64_v2_heldout_s31.json
      - encoder: cnn v3, shipped as front (v2's flags, 3x the data, 15 epochs)
        trained on: "seed 8, 60k frames: 4 kinds"
        evaluated on: test split of its dataset
        eval: eval_cnn64_v3.json
        metrics: metrics_cnn64_v3.csv
        training: 1 thread, a sweep on both cores
      - encoder: cnn v3, shipped as front
        trained on: "seed 8, 60k frames: 4 kinds"
        evaluated on: fresh set, seed 31 (same poses as above)
        eval: eval_cnn64_v3_heldout_s31.json
      - encoder: "cnn v4, default (front+top: two views; v3's flags, 20 epochs)"
        trained on: v3's poses (seed 8), front and top views
        evaluated on: test split of its dataset
        eval: eval_cnn64_v4.json
        metrics: metrics_cnn64_v4.csv
        training: 2 threads, idle machine
      - encoder: cnn v4, default (front+top)
        trained on: v3's poses (seed 8), front and top views
        evaluated on: fresh set, seed 31 (same poses as above)
        eval: eval_cnn64_v4_heldout_s31.json
      - encoder: cnn v3, shipped as front
        trained on: "seed 8, 60k frames: 4 kinds"
        evaluated on: fresh set, seed 31, 10x (holds the set above; frames/s beside a sweep)
        eval: eval_cnn64_v3_heldout_s31_15k.json
      - encoder: cnn v4, default (front+top)
        trained on: v3's poses (seed 8), front and top views
        evaluated on: fresh set, seed 31, 10x (holds the set above; frames/s beside a sweep)
        eval: eval_cnn64_v4_heldout_s31_15k.json

  docs/visual/fidelity_summary.csv:
    # `seqreward encoder fidelity --out` summaries copied to docs/visual/: summary -> encoder
    # label, the per-rollout CSV of the same rollouts, what the rollouts are
    rows: fidelity
    folder: docs/visual
    runs:
      fidelity.json:
        {encoder: first shipped, rollouts_csv: fidelity.csv, rollouts: rollouts before postures}
      fidelity_first_current_rollouts.json:
        {encoder: first shipped, rollouts_csv: fidelity_v2.csv, rollouts: current rollouts}
      fidelity_v2.json: {encoder: v2, rollouts_csv: fidelity_v2.csv, rollouts: current rollouts}
      fidelity_v3.json:
        {encoder: v3 (front), rollouts_csv: fidelity_v3.csv, rollouts: current rollouts}
      fidelity_v4.json:
        encoder: v4 (front+top), default
        rollouts_csv: fidelity_v4.csv
        rollouts: current rollouts
    rewards:
      - {reward: SDTW+, uncertainty: none, method: sdtw+, mode: none}
      - {reward: SDTW+, uncertainty: eq. 5 (scaled distance), method: sdtw+, mode: distance}
      - {reward: SDTW+, uncertainty: confidence x reward, method: sdtw+, mode: reward}
      - {reward: SDTW (no bonus), uncertainty: none, method: sdtw, mode: none}
      - {reward: SDTW (no bonus), uncertainty: eq. 5, method: sdtw, mode: distance}
    subsets: [standing, fell, all]

  docs/visual/fidelity_oracle.csv:
    # fidelity of plain rewards with one part of the encoder's error taken out
    # (`encoder fidelity --oracle`), the same rollouts as fidelity_v3.json
    rows: json-columns
    folder: docs/visual
    label: encoder
    min_rows: 2
    runs:
      fidelity_v3.json: v3 as trained
      fidelity_v3_oracle_depth.json: v3, depth error taken out (--oracle depth)
      fidelity_v3_oracle_image_plane.json: v3, image-plane error taken out (--oracle image-plane)
      fidelity_v4.json: "v4 (front+top: a top camera sees the front camera's depth) as trained"
    columns:
      "SDTW, standing: mean": spearman_sdtw_none_standing_mean
      "SDTW, standing: median": spearman_sdtw_none_standing_median
      "SDTW+, standing: mean": spearman_sdtw+_none_standing_mean
      "SDTW, all rollouts: mean": spearman_sdtw_none_all_mean

  docs/humanoid/standing_control_100k.csv:
    # Issue 24, part 1: the stability reward alone (`reward: none`), CrossQ 256, 100k steps
    rows: scores-by-task
    sweep: results/humanoid-control
    scores:
      final_success: ordered success
      last3_success: ordered success, last 3
      final_standing_fraction: steps standing
      final_ends_standing: ends standing

  docs/humanoid/budget_5x.csv:
    # Issue 24, part 3: the same two tasks at 100k (the six-task sweep and the control) and 500k
    rows: budget-by-method
    tasks: [left-arm-up, both-arms-out]
    methods: [none, sdtw+, dtw+, ot]
    scores:
      final_success: IQM final success
      final_standing_success: IQM standing-aware success
    sweeps:
      - sweep: [results/humanoid-cpu, results/humanoid-control]
        label: 100k
      - sweep: results/humanoid-500k
        label: 500k

  docs/metaworld/audit.csv:
    # Issue 23: `seqreward audit metaworld --task T --methods sdtw+ dtw+ ot dtw temporal-ot orca
    # --option sdtw+:gamma=5,1,0.1,0.01 --option orca:tau=0.03,0.1,0.3 --seeds 1,2,3,4,5
    # --out docs/metaworld/audit-T`: the expert's rank among 5 reference policies (margin)
    rows: policy-audit
    audit: docs/metaworld/audit-{task}
    tasks: [button-press, door-close, window-open, door-lock, door-open, lever-pull, hand-insert,
      push, basketball, stick-push]

  docs/metaworld/audit_learned_button_press.csv:
    # Issue 23: the comparison's trained policies as reference policies, seed 1 of ORCA and
    # SDTW+ (`seqreward audit metaworld --task T --methods sdtw+ orca ot temporal-ot dtw
    # --option sdtw+:gamma=0.1 --option orca:tau=0.3 --option temporal-ot:eps=0.01 --seeds
    # 1,2,3,4,5 --policy-runs R/orca/crossq-seed1 R/sdtw+/crossq-seed1 --out
    # docs/metaworld/audit-learned-T`, R = results/metaworld-cpu/runs/T where the sweep ran:
    # model.zip is not in git): rank (return scaled to the reward's range over the policies)
    rows: policy-returns
    audit: docs/metaworld/audit-learned-button-press

  docs/metaworld/audit_learned_door_close.csv:
    # the same on door-close
    rows: policy-returns
    audit: docs/metaworld/audit-learned-door-close

  docs/metaworld/audit_learned_window_open.csv:
    # the same on window-open
    rows: policy-returns
    audit: docs/metaworld/audit-learned-window-open

  docs/metaworld/audit_learned_stick_push.csv:
    # Issue 36: the same on two of the six new tasks, to name the diagnosis's misses: stick-push
    # (ORCA seed 1 learns it, SDTW+ seed 1 does not)
    rows: policy-returns
    audit: docs/metaworld/audit-learned-stick-push

  docs/metaworld/audit_learned_basketball.csv:
    # and basketball (neither learns it)
    rows: policy-returns
    audit: docs/metaworld/audit-learned-basketball

  docs/diagnosis/miss_kinds.csv:
    # Issues 35 and 36: which kind each miss of the diagnosis on the misaligned comparison is,
    # read off the learned-policy audits (the missed reward's own seed-1 policy against the
    # expert, under that reward); tasks without such an audit are left out
    # and, from issue 44's learner-budget study, each "learner missed" replaced by what was
    # measured (docs/metaworld/budget-study.md's rule): the missed reward with more updates,
    # the task's own reward at each ratio
    rows: miss-kinds
    validation: docs/diagnosis/validation.csv
    validation_sweep: metaworld-cpu
    study:
      - {sweep: results/metaworld-cpu, ratio: 0.125, demo: medium}
      - {sweep: results/metaworld-budget/env-0.125, ratio: 0.125, demo: medium,
         plan: experiments/metaworld-budget-env.yaml}
      - {sweep: results/metaworld-budget/ratio-0.5, ratio: 0.5, demo: medium,
         plan: experiments/metaworld-budget-0.5.yaml}
      - {sweep: results/metaworld-budget/ratio-1.0, ratio: 1.0, demo: medium,
         plan: experiments/metaworld-budget-1.0.yaml}
      - {sweep: results/metaworld-budget/temporal-ot-0.5, ratio: 0.5, demo: medium,
         plan: experiments/metaworld-budget-tot.yaml}
    audits:
      - {task: button-press, audit: docs/metaworld/audit-learned-button-press}
      - {task: door-close, audit: docs/metaworld/audit-learned-door-close}
      - {task: window-open, audit: docs/metaworld/audit-learned-window-open}
      # door-lock's seed-1 policies were not kept: its three missed rewards' seed-1 runs were
      # trained again with the sweep's config (2026-12-24; final success steps 0, as recorded,
      # though not bit for bit: the recorded ones ran on another machine)
      - {task: door-lock, audit: docs/metaworld/audit-learned-door-lock}
      - {task: door-open, audit: docs/metaworld/audit-learned-door-open}
      - {task: lever-pull, audit: docs/metaworld/audit-learned-lever-pull}
      - {task: hand-insert, audit: docs/metaworld/audit-learned-hand-insert}
      - {task: basketball, audit: docs/metaworld/audit-learned-basketball}
      - {task: stick-push, audit: docs/metaworld/audit-learned-stick-push}

  docs/metaworld/audit_aligned_button_press.csv:
    # the same policies (trained on the misaligned demo) scored against the aligned demo
    # (`... --misalign none ... --out docs/metaworld/audit-aligned-T`), before the aligned sweep
    rows: policy-returns
    audit: docs/metaworld/audit-aligned-button-press

  docs/metaworld/audit_aligned_door_close.csv:
    # the same on door-close
    rows: policy-returns
    audit: docs/metaworld/audit-aligned-door-close

  docs/metaworld/audit_aligned_learned_button_press.csv:
    # the aligned sweep's own seed-0 policies of OT, DTW and SDTW+ against the aligned demo
    # (`seqreward audit metaworld --task button-press --misalign none --methods sdtw+ orca ot
    # temporal-ot dtw --option sdtw+:gamma=0.1 --option orca:tau=0.3 --option
    # temporal-ot:eps=0.01 --seeds 1,2,3,4,5 --policy-runs R/ot/crossq-seed0 R/dtw/crossq-seed0
    # R/sdtw+/crossq-seed0 --out docs/metaworld/audit-aligned-learned-button-press`,
    # R = results/metaworld-aligned/runs/button-press where the sweep ran)
    rows: policy-returns
    audit: docs/metaworld/audit-aligned-learned-button-press

  docs/metaworld/tuning.csv:
    # Issue 23: the tuning budget, 3 runs per reward on button-press (misaligned demo, seed 0,
    # 100k steps): final success steps, then the last-3 mean; the chosen values go into the
    # sweeps' per_reward (tests/test_sweep.py checks they agree)
    rows: tuning-choice
    sweep: results/metaworld-tuning
    score: final_success_steps
    tie: last3_success_steps
    prefer: {tau_reward: "0.1", reward_options: "eps=0.01"}  # a full tie keeps the default
    # ... except SDTW+, whose six runs all tie at 0: the audit (docs/metaworld/audit.csv) ranks
    # the expert first on all four tasks at gamma 0.1 (widest margins), last on three at 5
    prefer_method: {sdtw+: "gamma=0.1"}

  docs/metaworld/comparison.csv:
    # Issue 23: ORCA's comparison on 2 CPU cores (experiments/metaworld-cpu.yaml: misaligned
    # demos, CrossQ, 150k steps, 3 seeds): mean success steps per evaluation episode (of 63) at
    # the last evaluation, beside the authors' development numbers at 1M steps (DDPG, ResNet50
    # features; ORCA from scratch and TemporalOT are the only per-task numbers they give)
    rows: tasks-by-method
    sweep: results/metaworld-cpu
    score: final_success_steps
    # the comparison's five rewards; the nearest-frame baseline ran on four of its tasks and has
    # a table of its own (docs/metaworld/nearest_vs.csv)
    methods: [sdtw+, orca, temporal-ot, ot, dtw]
    mean_label: mean over tasks
    iqm_label: IQM over tasks x seeds
    published:
      label: authors, 1M steps
      tasks:
        button-press: {orca: 14.30, temporal-ot: 3.20}
        door-close: {orca: 31.70, temporal-ot: 7.13}
        window-open: {orca: 15.53, temporal-ot: 4.60}
        door-lock: {orca: 7.27, temporal-ot: 0.00}
        door-open: {orca: 22.47, temporal-ot: 1.13}
        lever-pull: {orca: 12.43, temporal-ot: 3.23}
        hand-insert: {orca: 2.67, temporal-ot: 0.00}
        push: {orca: 0.50, temporal-ot: 0.33}
        basketball: {orca: 3.17, temporal-ot: 0.37}
        stick-push: {orca: 12.43, temporal-ot: 9.77}
    # their means over all ten tasks (ORCA: from scratch; no SDTW+ column anywhere)
    paper:
      label: authors, mean over 10 tasks, 1M steps
      values: {orca: "12.25", temporal-ot: "2.98", ot: "0.83", dtw: "0.16"}
      otherwise: "-"

  docs/metaworld/orca_vs.csv:
    # Issue 23, ORCA's claim: ORCA above TemporalOT, OT and DTW on misaligned demos, here with
    # P(ORCA > method) over tasks x seeds (rliable's CIs, from the runs' summaries), at 150k
    # steps: on the first comparison's four tasks, then (issue 36) on all ten
    rows: budget-by-method
    tasks: [button-press, door-close, window-open, door-lock, door-open, lever-pull, hand-insert,
      push, basketball, stick-push]
    methods: [orca, sdtw+, temporal-ot, ot, dtw]
    reference: orca
    label_column: tasks
    scores:
      final_success_steps: IQM success steps
      final_success: IQM success at any step
      final_last_success: IQM success at the last step
    sweeps:
      - sweep: results/metaworld-cpu
        label: the first four
        tasks: [button-press, door-close, window-open, door-lock]
      - sweep: results/metaworld-cpu
        label: all ten

  docs/metaworld/comparison_claims.csv:
    # Issue 36: ORCA's claims on its misaligned table checked on every task recorded so far
    # (ten once the sweep is in): the ranking by IQM success steps over tasks x seeds with
    # P(ORCA > method), then ORCA against TemporalOT per task, the two the authors give per task
    rows: claims
    sweep: results/metaworld-cpu
    score: final_success_steps
    reference: orca
    methods: [sdtw+, orca, temporal-ot, ot, dtw]
    seeds_column: seeds per task
    claims:
      - check: highest-iqm
        claim: ORCA has the highest success (its misaligned table; SDTW+ added here)
        paper: "means over ten tasks: ORCA 12.25, TemporalOT 2.98, OT 0.83, DTW 0.16"
      - check: beats
        method: temporal-ot
        claim: ORCA beats TemporalOT
        paper: 12.25 against 2.98
      - check: beats
        method: ot
        claim: ORCA beats OT
        paper: 12.25 against 0.83
      - check: beats
        method: dtw
        claim: ORCA beats DTW
        paper: 12.25 against 0.16
      - check: leads-per-task
        claim: "{task}: ORCA ahead of every other reward"
        paper:
          button-press: ORCA 14.30, TemporalOT 3.20
          door-close: ORCA 31.70, TemporalOT 7.13
          window-open: ORCA 15.53, TemporalOT 4.60
          door-lock: ORCA 7.27, TemporalOT 0.00
          door-open: ORCA 22.47, TemporalOT 1.13
          lever-pull: ORCA 12.43, TemporalOT 3.23
          hand-insert: ORCA 2.67, TemporalOT 0.00
          push: ORCA 0.50, TemporalOT 0.33
          basketball: ORCA 3.17, TemporalOT 0.37
          stick-push: ORCA 12.43, TemporalOT 9.77

  docs/metaworld/nearest_vs.csv:
    # Issue 36: is alignment necessary here? The nearest-frame reward (experiments/
    # metaworld-nearest.yaml, its runs in results/metaworld-nearest) against every reward
    # on the four tasks it ran, misaligned demos: IQM over tasks x seeds, P(nearest > method);
    # a method is listed once it has a run on every task
    rows: budget-by-method
    tasks: [button-press, door-close, window-open, door-lock]
    methods: [nearest, orca, sdtw+, temporal-ot, ot, dtw]
    reference: nearest
    label_column: demos
    scores:
      final_success_steps: IQM success steps
      final_success: IQM success at any step
    sweeps:
      - sweep: [results/metaworld-cpu, results/metaworld-nearest]
        label: misaligned

  docs/metaworld/nearest_vs_aligned.csv:
    # Issue 36: the same on the two aligned tasks (experiments/metaworld-aligned-nearest.yaml,
    # its runs in results/metaworld-aligned/nearest)
    rows: budget-by-method
    tasks: [button-press, door-close]
    methods: [nearest, orca, sdtw+, temporal-ot, ot, dtw]
    reference: nearest
    label_column: demos
    scores:
      final_success_steps: IQM success steps
      final_success: IQM success at any step
    sweeps:
      - sweep: results/metaworld-aligned
        label: aligned

  docs/metaworld/aligned.csv:
    # Issue 23: what aligned demos change (experiments/metaworld-aligned.yaml: the scripted demo
    # kept whole, two tasks, otherwise as docs/metaworld/comparison.csv); the authors give only
    # their means over ten tasks on aligned demos
    rows: tasks-by-method
    sweep: results/metaworld-aligned
    score: final_success_steps
    mean_label: mean over tasks
    iqm_label: IQM over tasks x seeds
    paper:
      label: authors, mean over 10 tasks, 1M steps
      values: {orca: "11.03", temporal-ot: "12.14", ot: "12.33"}
      otherwise: "-"

  docs/metaworld/aligned_vs_misaligned.csv:
    # Issue 23: the same two tasks, the same settings, misaligned demos (the comparison's runs)
    # against aligned ones: IQM over tasks x seeds and P(ORCA > method), rliable's CIs
    rows: budget-by-method
    label_column: demo
    tasks: [button-press, door-close]
    methods: [orca, sdtw+, temporal-ot, ot, dtw]
    reference: orca
    scores:
      final_success_steps: IQM success steps
      final_success: IQM success at any step
      final_last_success: IQM success at the last step
    sweeps:
      - sweep: results/metaworld-cpu
        label: misaligned
      - sweep: results/metaworld-aligned
        label: aligned

  docs/metaworld/orca_tot.csv:
    # Issue 23: ORCA's plotted "ORCA", TemporalOT for half the budget then ORCA
    # (experiments/metaworld-orca-tot.yaml: the comparison's tasks, seeds, demos and 150k steps,
    # the switch at 75,096), per task; the authors give only its mean over their ten tasks
    rows: tasks-by-method
    sweep: results/metaworld-orca-tot
    score: final_success_steps
    mean_label: mean over tasks
    iqm_label: IQM over tasks x seeds
    reference: orca
    paper:
      label: authors (ORCA after TemporalOT), mean over 10 tasks, 1M steps
      values: {orca: "13.41"}
      otherwise: "-"

  docs/metaworld/orca_pretrain.csv:
    # the same four tasks: ORCA from scratch and TemporalOT (the comparison's runs) beside ORCA
    # after TemporalOT, IQM over tasks x seeds and P(ORCA > method) within a start, rliable's CIs
    rows: budget-by-method
    label_column: ORCA's start
    tasks: [button-press, door-close, window-open, door-lock]
    methods: [orca, temporal-ot]
    reference: orca
    scores:
      final_success_steps: IQM success steps
      final_success: IQM success at any step
      final_last_success: IQM success at the last step
    sweeps:
      - sweep: results/metaworld-cpu
        label: from scratch
      - sweep: results/metaworld-orca-tot
        label: after TemporalOT (75k)

  docs/metaworld/aligned_orca_tau.csv:
    # Issue 23, after the aligned sweep: ORCA at tau 1 and 3 on the same aligned demos
    # (experiments/metaworld-aligned-orca-tau.yaml, a sensitivity check outside the comparison's
    # equal tuning budget) beside the aligned sweep's rewards ("orca": its tau 0.3, tuned on the
    # misaligned demo): IQM over tasks x seeds and P(SDTW+ > method), rliable's CIs
    rows: budget-by-method
    label_column: demo
    by_setting: true
    tasks: [button-press, door-close]
    methods: [sdtw+, orca, "orca (tau_reward=1.0)", "orca (tau_reward=3.0)", temporal-ot, ot, dtw]
    reference: sdtw+
    scores:
      final_success_steps: IQM success steps
      final_success: IQM success at any step
      final_last_success: IQM success at the last step
    sweeps:
      - sweep: [results/metaworld-aligned, results/metaworld-aligned-orca-tau]
        label: aligned

  docs/learner_budgets.csv:
    # Issue 44: every learning comparison's learner budget, agent steps and gradient updates
    # (medians over its runs, from the runs' summaries; a record before summary.json counted
    # updates gets what its config made), beside the authors' (ORCA: DrQ-v2's DDPG updates
    # every other step from step 500 for 1M steps; the paper's humanoid SAC: SB3's default of
    # one update per step for 2M steps)
    rows: learner-budget
    comparisons:
      - label: Meta-World, ten tasks, misaligned (results/metaworld-cpu)
        sweep: results/metaworld-cpu
        learner: CrossQ, 8 envs
        authors: &orca_learner {learner: "DrQ-v2 DDPG (ORCA)", steps: 1M, updates: ~500k}
      - label: Meta-World, aligned (results/metaworld-aligned)
        sweep: results/metaworld-aligned
        learner: CrossQ, 8 envs
        authors: *orca_learner
      - label: Meta-World, nearest frame (results/metaworld-nearest)
        sweep: results/metaworld-nearest
        learner: CrossQ, 8 envs
        authors: *orca_learner
      - label: Meta-World, ORCA after TemporalOT (results/metaworld-orca-tot)
        sweep: results/metaworld-orca-tot
        learner: CrossQ, 8 envs
        authors: *orca_learner
      - label: Humanoid, six tasks (results/humanoid-cpu)
        sweep: results/humanoid-cpu
        learner: CrossQ (critic 256), 8 envs
        authors: &paper_sac {learner: "SAC (the paper)", steps: 2M, updates: ~2M}
      - label: Humanoid, five times the budget (results/humanoid-500k)
        sweep: results/humanoid-500k
        learner: CrossQ (critic 256), 8 envs
        authors: *paper_sac
      - label: Humanoid, standing control (results/humanoid-control)
        sweep: results/humanoid-control
        learner: CrossQ (critic 256), 8 envs
        authors: *paper_sac
      - label: Humanoid from video (results/visual-front-top)
        sweep: results/visual-front-top
        learner: CrossQ (critic 256), 8 envs
        authors: *paper_sac
      - label: Humanoid, SAC against CrossQ, SAC runs (docs/humanoid_runs)
        records: docs/humanoid_runs
        pattern: "*_sac-seed9.summary.json"
        env: humanoid
        learner: SAC, 8 envs
        authors: *paper_sac
      - label: Humanoid, SAC against CrossQ, CrossQ runs (docs/humanoid_runs)
        records: docs/humanoid_runs
        pattern: "*_crossq*-seed9.summary.json"
        env: humanoid
        learner: CrossQ, 8 envs
        authors: *paper_sac

  docs/metaworld/budget_study.csv:
    # Issue 44's study (docs/metaworld/budget-study.md): per task, reward, update ratio and
    # demo, the final success steps per episode [95% CI over 3 seeds], the seeds above 0 (a
    # cell learns on 2 of 3), updates and wall time per run (medians); the 0.125 column of
    # ORCA, TemporalOT and OT is the comparison's own records
    rows: budget-study
    sources:
      - {sweep: results/metaworld-cpu, ratio: 0.125, demo: medium, rewards: [orca],
         tasks: [door-lock, basketball, door-open, lever-pull, window-open, push]}
      - {sweep: results/metaworld-cpu, ratio: 0.125, demo: medium, rewards: [temporal-ot],
         tasks: [stick-push, door-close]}
      - {sweep: results/metaworld-aligned, ratio: 0.125, demo: none, rewards: [orca, ot],
         tasks: [button-press, door-close]}
      - {sweep: results/metaworld-budget/env-0.125, ratio: 0.125, demo: medium,
         plan: experiments/metaworld-budget-env.yaml}
      - {sweep: results/metaworld-budget/ratio-0.5, ratio: 0.5, demo: medium,
         plan: experiments/metaworld-budget-0.5.yaml}
      - {sweep: results/metaworld-budget/ratio-1.0, ratio: 1.0, demo: medium,
         plan: experiments/metaworld-budget-1.0.yaml}
      - {sweep: results/metaworld-budget/temporal-ot-0.5, ratio: 0.5, demo: medium,
         plan: experiments/metaworld-budget-tot.yaml}
      - {sweep: results/metaworld-budget/aligned-0.5, ratio: 0.5, demo: none}
    published:
      button-press: {orca: 14.30, temporal-ot: 3.20}
      door-close: {orca: 31.70, temporal-ot: 7.13}
      window-open: {orca: 15.53, temporal-ot: 4.60}
      door-lock: {orca: 7.27, temporal-ot: 0.00}
      door-open: {orca: 22.47, temporal-ot: 1.13}
      lever-pull: {orca: 12.43, temporal-ot: 3.23}
      hand-insert: {orca: 2.67, temporal-ot: 0.00}
      push: {orca: 0.50, temporal-ot: 0.33}
      basketball: {orca: 3.17, temporal-ot: 0.37}
      stick-push: {orca: 12.43, temporal-ot: 9.77}

  docs/metaworld/ceiling.csv:
    # Issue 44: each reward of the comparison beside the learner's ceiling at the same budget
    # (0.125 updates per step, 150k steps): the task's own reward (--reward env, 3 seeds); a
    # reward that does not learn a task the ceiling learns fails there, one that does not
    # learn a task the ceiling does not learn either meets a task beyond the learner. env does
    # not read the demo, so its ten tasks' runs are the ceiling of the aligned demos too
    rows: ceiling
    methods: [orca, sdtw+, temporal-ot, ot, dtw]
    sources:
      - {sweep: results/metaworld-cpu, demo: medium, ceiling: results/metaworld-budget/env-0.125}
      - {sweep: results/metaworld-aligned, demo: none,
         ceiling: results/metaworld-budget/env-0.125}

  docs/diagnosis/ceiling-fifty.csv:
    # Issue 45's eight tasks the same way (2 seeds, a majority is both; env in the same sweep;
    # auto: the recommendation where it is none of the three rows, pooled from its own sweep)
    rows: ceiling
    methods: [orca, sdtw+, temporal-ot, auto]
    seeds: 2
    sources:
      - {sweep: results/metaworld-fifty, demo: fast}

  docs/metaworld/budget_decision.csv:
    # Issue 44's decision rule (docs/metaworld/budget-study.md), applied to the records: per
    # ratio, ORCA's IQM [95% CI] of the final success steps on the tasks it ran, 0.125's on the
    # same tasks, whether it qualifies, its IQM on the four unreproduced tasks; then the decision
    # and the cost of rerunning the ten-task comparison (150 runs, two at a time) at that ratio
    rows: budget-decision
    four: [door-lock, basketball, door-open, lever-pull]
    sources:
      - {sweep: results/metaworld-cpu, ratio: 0.125,
         tasks: [door-lock, basketball, door-open, lever-pull, window-open, push]}
      - {sweep: results/metaworld-budget/ratio-0.5, ratio: 0.5,
         tasks: [door-lock, basketball, door-open, lever-pull, window-open, push]}
      - {sweep: results/metaworld-budget/ratio-1.0, ratio: 1.0,
         tasks: [door-lock, basketball, door-open, lever-pull]}
