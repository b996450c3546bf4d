# Chapter 6: DDA, the data-reduction ensemble learning algorithm (LP master problem + CNN base
# learners), on the CIFAR-10 binary problems of section 6.4. Every value the thesis states is
# marked with its table; every other value names its source. All methods are one task function,
# reproductions.ch6.task:run (its DDAJobParams dataclass lists and checks the fields).
#
# Budgets. full = the thesis's run counts (Tables 6.1-6.7: 20, 10, 10, 10, 5, 5 runs) on
# 10,000 training and 2,000 validation images per problem. quick = 2,000 training and 1,000
# validation images (a class-stratified subset drawn with the run's seed), 3-6 runs per arm,
# plus 5 DDA NL runs on Experiment B at the full size (experiment data_size); 141 jobs,
# estimated 2.1 h on 2 cores from the table below, measured 65 min. smoke = 240/120 images,
# 1-3 iterations: the pipeline end to end in about 2-3 minutes (it runs in the test suite).
#
# estimated_seconds (one job, used by --dry-run until records of the same jobs exist) were
# measured with `python -m reproductions.ch6.timing quick --only <experiment>/<method>` on this
# project's 2-core x86_64 machine, torch 2.13 CPU, one torch thread per job, two jobs at a time
# and other work beside them (load average 4-5). Quick, seconds per job: dda_fix5 91, dda_gen6
# 50, dda_nl_nogen 78, dda_nl 91, dda_ll 91, dda_nu07 17 (stopped by (6.13) after 2 refinement
# learners; other nu take longer), dda_strong 93, bigcnn_strong 204, bagging_t69 129, bagging
# with Table 6.10 learners about 200, dda_nl_all 105, dda_nl_30 92, dda_ll_30 89. Full-size
# estimates are 5x the quick ones (5x the images); the full-size DDA NL runs of data_size took
# 103-129 s each (10 refinement iterations), so these are generous.
chapter: ch6
title: "DDA: optimising ensemble models via column generation (thesis chapter 6)"

envs:
  cifar10-3v8:
    label: "CIFAR-10 3 vs 8 (Experiment A, easy)"
    # section 6.4: cat (3) vs ship (8); 10,000 training images of the two classes and their
    # 2,000 test images as validation set
    kwargs: {dataset: cifar10, classes: [3, 8], n_train: 10000, n_val: 2000}
  cifar10-3v2:
    label: "CIFAR-10 3 vs 2 (Experiment B, hard)"
    kwargs: {dataset: cifar10, classes: [3, 2], n_train: 10000, n_val: 2000}
  mnist-like:
    # Figure 6.2 runs "over MNIST instances" without naming the classes: 4 vs 9 (a hard MNIST
    # pair) is our choice. MNIST is not on this machine; Fashion-MNIST (Debian's
    # dataset-fashion-mnist, T-shirt/top vs shirt) stands in, scikit-learn's digits as a last
    # resort. The figure names the data set actually used.
    label: "MNIST 4 vs 9 (or a stand-in)"
    kwargs:
      candidates:
        - {dataset: mnist, classes: [4, 9]}
        - {dataset: fashion-mnist, classes: [0, 6]}
        - {dataset: digits, classes: [4, 9]}
      n_train: 10000
      n_val: 2000

algorithms:
  # ---- Tables 6.2-6.4: Table 6.8 meta-parameters (nu = sigma = 0.2), Table 6.9 learners.
  # The thesis does not say how long the refinement phase runs for the tables; here: at most 10
  # iterations, stopped earlier by the LPBoost criterion (6.13) with epsilon 1e-3.
  # weight_init keras (every method): Keras's layer defaults, as the thesis's TensorFlow code had
  # (Glorot-uniform weights, zero biases; PyTorch's defaults left Table 6.10's relu output unit
  # dead, i.e. the learner constant, in 3 of 5 weak-learner runs of the earlier quick records).
  # degenerate_action "refit": a learner with (near-)constant outputs over T never enters the
  # master problem; it is refitted with a new seed up to twice, then the phase ends (not in the
  # thesis; agents/ensembles/dda/algorithm.py and the report's "Why refinement learners degenerate").
  dda_nl:
    entry: reproductions.ch6.task:run
    label: "DDA NL"
    source: "Algorithm 6.1, Tables 6.8 and 6.9; refinement length not stated (10, (6.13) with eps 1e-3)"
    params: &dda_nl {method: dda, variant: NL, learners: table_6_9, nu: 0.2, sigma: 0.2, generation_stop: relative,
                     max_generation_iters: 10, refinement_iters: 10, stop_eps: 1.0e-3, degenerate_action: refit, max_refits: 2,
                     weight_init: keras}
  # LL: the linear pricing loss on the active set R weighted by u, after 4 of its 8 epochs of
  # u-weighted cross-entropy (not in the thesis: from a fresh start the linear loss collapses to
  # the constant learner, see the report). (6.18) sums over all of T, as DECOLEARN's linear
  # pricing problem does: that reading is diag_ll_all and, without generation phase, LPBoost.
  dda_ll:
    entry: reproductions.ch6.task:run
    label: "DDA LL"
    source: "as dda_nl with the linear pricing loss (6.18) in the refinement phase (on R, 4 warm-up epochs)"
    params: &dda_ll {<<: *dda_nl, variant: LL, linear_warmup_epochs: 4}
  # ---- LPBoost (Demiriz, Bennett and Shawe-Taylor 2002), the algorithm DDA builds on (not in the
  # thesis's tables): same master, same learners, every learner fitted on all of T with the
  # linear loss weighted by u (4 warm-up epochs as dda_ll), no generation phase, (6.13).
  lpboost_t69:
    entry: reproductions.ch6.task:run
    label: "LPBoost"
    source: "not in the thesis: Demiriz et al. 2002 with the Table 6.9 refinement learner, nu 0.2, at most 10 columns after the first"
    params: &lpb69 {<<: *dda_ll, method: lpboost}
  lpboost_strong:
    entry: reproductions.ch6.task:run
    label: "LPBoost, strong learners"
    source: "not in the thesis: LPBoost with Table 6.10's strong learners, nu 0.5 as Table 6.6"
    params: &lpbS {<<: *dda_ll, method: lpboost, learners: table_6_10_strong, nu: 0.5, linear_warmup_epochs: 3}
  lpboost_weak:
    entry: reproductions.ch6.task:run
    label: "LPBoost, weak learners"
    source: "not in the thesis: LPBoost with Table 6.10's weak learners, nu 0.5 as Table 6.7 (5 refits, as dda_weak)"
    params: &lpbW {<<: *dda_ll, method: lpboost, learners: table_6_10_weak, nu: 0.5, linear_warmup_epochs: 3, max_refits: 5}
  # ---- "Why refinement learners degenerate": each a variant of dda_ll / dda_nl that isolates one
  # cause (the report's root-cause section reads these beside ll_nl, nu and all_data)
  diag_ll_off:
    entry: reproductions.ch6.task:run
    label: "LL as before: no guard, no warm-up"
    source: "diagnosis: dda_ll with degenerate_action off and linear_warmup_epochs 0"
    params: &dll_off {<<: *dda_ll, degenerate_action: "off", linear_warmup_epochs: 0}
  diag_ll_guard:
    entry: reproductions.ch6.task:run
    label: "LL, guard, no warm-up"
    source: "diagnosis: dda_ll with linear_warmup_epochs 0"
    params: &dll_guard {<<: *dda_ll, linear_warmup_epochs: 0}
  diag_ll_all:
    entry: reproductions.ch6.task:run
    label: "LL on all of T (6.18)"
    source: "diagnosis: dda_ll with its learners fitted on all of T weighted by u (DECOLEARN's reading)"
    params: &dll_all {<<: *dda_ll, refine_on: all}
  diag_nl_off:
    entry: reproductions.ch6.task:run
    label: "NL as before: no guard"
    source: "diagnosis: dda_nl with degenerate_action off"
    params: &dnl_off {<<: *dda_nl, degenerate_action: "off"}
  diag_nl_e32:
    entry: reproductions.ch6.task:run
    label: "NL, 32 refinement epochs"
    source: "diagnosis: dda_nl with 4x the refinement epochs (more optimisation steps on the few points of R)"
    params: &dnl_e32 {<<: *dda_nl, refinement: {epochs: 32}}
  dda_nl_nogen:
    entry: reproductions.ch6.task:run
    label: "DDA NL without generation phase"
    source: "Table 6.2, left column"
    params: &dda_nl_nogen {<<: *dda_nl, generation_phase: false}
  # ---- Table 6.1 and Figure 6.1: the state one iteration after the generation phase
  dda_fix5:
    entry: reproductions.ch6.task:run
    label: "Fix 5 iterations"
    source: "Table 6.1: exactly 5 generation iterations, then 1 refinement iteration"
    params: &dda_fix5 {<<: *dda_nl, generation_stop: fixed, max_generation_iters: 5, refinement_iters: 1, stop_eps: null}
  dda_rel:
    entry: reproductions.ch6.task:run
    label: "relative progress"
    source: "Table 6.1: line 11 of Algorithm 6.1 with sigma 0.2 (cap 10), then 1 refinement iteration"
    params: &dda_rel {<<: *dda_nl, generation_stop: relative, max_generation_iters: 10, refinement_iters: 1, stop_eps: null}
  # ---- Figure 6.2: six generation iterations on an MNIST-like pair
  dda_gen6:
    entry: reproductions.ch6.task:run
    label: "6 generation iterations"
    source: "Figure 6.2 (six generated learners), then 1 refinement iteration"
    params: &dda_gen6 {<<: *dda_nl, generation_stop: fixed, max_generation_iters: 6, refinement_iters: 1, stop_eps: null}
  # ---- Table 6.5: nu varied, Experiment B
  dda_nu01: {entry: reproductions.ch6.task:run, label: "ν = 0.1", source: Table 6.5, params: &nu01 {<<: *dda_nl, nu: 0.1}}
  dda_nu04: {entry: reproductions.ch6.task:run, label: "ν = 0.4", source: Table 6.5, params: &nu04 {<<: *dda_nl, nu: 0.4}}
  dda_nu05: {entry: reproductions.ch6.task:run, label: "ν = 0.5", source: Table 6.5, params: &nu05 {<<: *dda_nl, nu: 0.5}}
  dda_nu06: {entry: reproductions.ch6.task:run, label: "ν = 0.6", source: Table 6.5, params: &nu06 {<<: *dda_nl, nu: 0.6}}
  dda_nu07: {entry: reproductions.ch6.task:run, label: "ν = 0.7", source: Table 6.5, params: &nu07 {<<: *dda_nl, nu: 0.7}}
  dda_nu08: {entry: reproductions.ch6.task:run, label: "ν = 0.8", source: Table 6.5, params: &nu08 {<<: *dda_nl, nu: 0.8}}
  dda_nu10: {entry: reproductions.ch6.task:run, label: "ν = 1.0", source: Table 6.5, params: &nu10 {<<: *dda_nl, nu: 1.0}}
  # ---- Tables 6.6 and 6.7: Table 6.10 learners, nu = 0.5
  dda_strong:
    entry: reproductions.ch6.task:run
    label: "DDA, strong learners"
    source: "Table 6.6 (nu 0.5) with Table 6.10's strong learners"
    params: &dda_strong {<<: *dda_nl, learners: table_6_10_strong, nu: 0.5}
  # Table 6.10's weak learners have a relu output unit, which dies (the learner turns constant) in about a
  # third of the fits here even with Keras's zero biases: up to 5 refits instead of 2, else one run in
  # five fails at its initial learner (measured in the quick run).
  dda_weak:
    entry: reproductions.ch6.task:run
    label: "DDA, weak learners"
    source: "Table 6.7 (nu 0.5) with Table 6.10's weak learners (5 refits of a degenerate learner)"
    params: &dda_weak {<<: *dda_nl, learners: table_6_10_weak, nu: 0.5, max_refits: 5}
  # ---- Baselines the thesis lacks. n_learners = 12: one initial + ~2 generation + 10 refinement
  # learners minus one, about the size of a DDA ensemble at the table settings (the report prints
  # the DDA runs' mean count beside it).
  bagging_t69:
    entry: reproductions.ch6.task:run
    label: "bagging (Table 6.9 learners)"
    source: "not in the thesis: 12 refinement-configuration learners on uniform bootstrap samples, equal weights"
    params: &bag69 {method: bagging, weight_init: keras, learners: table_6_9, n_learners: 12}
  bigcnn_t69:
    entry: reproductions.ch6.task:run
    label: "one CNN, 12x parameters (Table 6.9)"
    source: "not in the thesis: the refinement learner widened to 12 learners' parameters, trained on all of T"
    params: &big69 {method: big_cnn, weight_init: keras, learners: table_6_9, n_learners: 12}
  bagging_strong: {entry: reproductions.ch6.task:run, label: "bagging (strong learners)", source: "not in the thesis", params: &bagS {method: bagging, weight_init: keras, learners: table_6_10_strong, n_learners: 12}}
  bagging_weak: {entry: reproductions.ch6.task:run, label: "bagging (weak learners)", source: "not in the thesis", params: &bagW {method: bagging, weight_init: keras, learners: table_6_10_weak, n_learners: 12}}
  bigcnn_strong: {entry: reproductions.ch6.task:run, label: "one CNN, 12x parameters (strong)", source: "not in the thesis", params: &bigS {method: big_cnn, weight_init: keras, learners: table_6_10_strong, n_learners: 12}}
  bigcnn_weak: {entry: reproductions.ch6.task:run, label: "one CNN, 12x parameters (weak)", source: "not in the thesis", params: &bigW {method: big_cnn, weight_init: keras, learners: table_6_10_weak, n_learners: 12}}
  dda_nl_all:
    entry: reproductions.ch6.task:run
    label: "DDA NL, refinement learners on all of T"
    source: "not in the thesis: as dda_nl, each refinement learner fitted on all training images instead of the active set R"
    params: &nl_all {<<: *dda_nl, refine_on: all}
  # ---- Figures 6.3 and 6.4: 30 fixed refinement iterations, no stopping criterion
  dda_nl_30:
    entry: reproductions.ch6.task:run
    label: "NL"
    source: "Figure 6.4: 30 refinement iterations instead of a stopping criterion"
    params: &nl30 {<<: *dda_nl, refinement_iters: 30, stop_eps: null}
  dda_ll_30:
    entry: reproductions.ch6.task:run
    label: "LL"
    source: "Figure 6.4, LL variant"
    params: &ll30 {<<: *dda_ll, refinement_iters: 30, stop_eps: null}

# Reduced data for the quick and smoke profiles (profile params are per method, so every
# method of an experiment repeats them).
notes:
  quick_data: &qd {n_train: 2000, n_val: 1000}
  smoke_data: &sd {n_train: 240, n_val: 120}
  smoke_epochs: &se {epochs: 3}  # Table 6.10's learners train 7 epochs

experiments:
  gen_stop:
    kind: task
    description: "Table 6.1 and Figure 6.1: fixed (5) vs relative generation stopping, state one iteration later"
    algorithms: [dda_fix5, dda_rel]
    # The thesis does not name the instance of Table 6.1; its validation counts (335 and 649 of
    # 2,000) only fit Experiment A (the hard pair's best is 502), so A it is.
    envs: [cifar10-3v8]
    thesis_ids: ["Tab 6.1", "Fig 6.1"]
    profiles:
      smoke: {seeds: 1, params: {dda_fix5: {<<: *sd, max_generation_iters: 3}, dda_rel: *sd}, estimated_seconds: 12}
      quick: {seeds: 6, params: {dda_fix5: *qd, dda_rel: *qd}, estimated_seconds: 85}
      full: {seeds: 20, estimated_seconds: 430}
  gen_mnist:
    kind: task
    description: "Figure 6.2: weights of six generated learners and one iteration later, MNIST-like pair"
    algorithms: [dda_gen6]
    envs: [mnist-like]
    thesis_ids: ["Fig 6.2"]
    profiles:
      # smoke: more refits, so that the refinement learner of 48 active points that the figure needs
      # is found (at this size most are degenerate)
      smoke: {seeds: 1, params: {dda_gen6: {<<: *sd, max_generation_iters: 3, max_refits: 8}}, estimated_seconds: 6}
      quick: {seeds: 3, params: {dda_gen6: *qd}, estimated_seconds: 50}
      full: {seeds: 3, estimated_seconds: 250}
  gen_phase:
    kind: task
    description: "Table 6.2: DDA NL without the generation phase on Experiment B (the 'with' column is dda_nl of ll_nl, as in the thesis, whose Table 6.2 'with' column equals Table 6.4's NL column)"
    algorithms: [dda_nl_nogen]
    envs: [cifar10-3v2]
    thesis_ids: ["Tab 6.2"]
    profiles:
      smoke: {seeds: 1, params: {dda_nl_nogen: {<<: *sd, refinement_iters: 2}}, estimated_seconds: 8}
      quick: {seeds: 5, params: {dda_nl_nogen: *qd}, estimated_seconds: 78}
      full: {seeds: 10, estimated_seconds: 400}
  ll_nl:
    kind: task
    description: "Tables 6.3 and 6.4 (and 6.2's 'with' column): LL vs NL on Experiments A and B, LPBoost beside them"
    algorithms: [dda_ll, dda_nl, lpboost_t69]
    envs: [cifar10-3v8, cifar10-3v2]
    thesis_ids: ["Tab 6.2", "Tab 6.3", "Tab 6.4"]
    profiles:
      smoke: {seeds: 1, params: {dda_ll: {<<: *sd, refinement_iters: 2}, dda_nl: {<<: *sd, refinement_iters: 2}, lpboost_t69: {<<: *sd, refinement_iters: 2}}, estimated_seconds: 6}
      quick: {seeds: 5, params: {dda_ll: *qd, dda_nl: *qd, lpboost_t69: *qd}, estimated_seconds: 91}
      full: {seeds: 10, estimated_seconds: 460}
  diagnose:
    kind: task
    description: "Why refinement learners degenerate: LL and NL with one cause changed at a time (guard, warm-up, fit set, epochs), Experiment B"
    algorithms: [diag_ll_off, diag_ll_guard, diag_ll_all, diag_nl_off, diag_nl_e32]
    envs: [cifar10-3v2]
    thesis_ids: ["Tab 6.3", "Tab 6.4"]
    profiles:
      smoke:
        seeds: 1
        params:
          diag_ll_off: {<<: *sd, refinement_iters: 2}
          diag_ll_guard: {<<: *sd, refinement_iters: 2}
          diag_ll_all: {<<: *sd, refinement_iters: 2}
          diag_nl_off: {<<: *sd, refinement_iters: 2}
          diag_nl_e32: {<<: *sd, refinement_iters: 2, refinement: {epochs: 4}}
        estimated_seconds: 6
      quick:
        seeds: 3
        params: {diag_ll_off: *qd, diag_ll_guard: *qd, diag_ll_all: *qd, diag_nl_off: *qd, diag_nl_e32: *qd}
        estimated_seconds: 100
      full: {seeds: 5, estimated_seconds: 500}
  nu:
    kind: task
    description: "Table 6.5: nu in {0.1, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0}, DDA NL on Experiment B"
    algorithms: [dda_nu01, dda_nu04, dda_nu05, dda_nu06, dda_nu07, dda_nu08, dda_nu10]
    envs: [cifar10-3v2]
    thesis_ids: ["Tab 6.5"]
    profiles:
      smoke:
        seeds: 1
        params:
          dda_nu01: {<<: *sd, refinement_iters: 1}
          dda_nu04: {<<: *sd, refinement_iters: 1}
          dda_nu05: {<<: *sd, refinement_iters: 1}
          dda_nu06: {<<: *sd, refinement_iters: 1}
          dda_nu07: {<<: *sd, refinement_iters: 1}
          dda_nu08: {<<: *sd, refinement_iters: 1}
          dda_nu10: {<<: *sd, refinement_iters: 1}
        estimated_seconds: 5
      quick:
        seeds: 4
        params: {dda_nu01: *qd, dda_nu04: *qd, dda_nu05: *qd, dda_nu06: *qd, dda_nu07: *qd, dda_nu08: *qd, dda_nu10: *qd}
        estimated_seconds: 50
      full: {seeds: 5, estimated_seconds: 250}
  strong_weak:
    kind: task
    description: "Tables 6.6 and 6.7: best learner vs ensemble with Table 6.10's strong and weak learners (nu 0.5, Experiment B), with the bagging and one-big-CNN baselines"
    algorithms: [dda_strong, dda_weak, lpboost_strong, lpboost_weak, bagging_strong, bagging_weak, bigcnn_strong, bigcnn_weak]
    # The thesis does not name the instance; its validation accuracies (72-82 %) fit the hard
    # pair (Experiment B), whose single learners reach about 75 % (Table 6.5).
    envs: [cifar10-3v2]
    thesis_ids: ["Tab 6.6", "Tab 6.7"]
    profiles:
      smoke:
        seeds: 1
        params:
          dda_strong: {<<: *sd, refinement_iters: 2, max_generation_iters: 2, initial: *se, generation: *se, refinement: *se}
          dda_weak: {<<: *sd, refinement_iters: 2, max_generation_iters: 2, initial: *se, generation: *se, refinement: *se}
          lpboost_strong: {<<: *sd, refinement_iters: 2, linear_warmup_epochs: 1, initial: *se, generation: *se, refinement: *se}
          lpboost_weak: {<<: *sd, refinement_iters: 2, linear_warmup_epochs: 1, initial: *se, generation: *se, refinement: *se}
          bagging_strong: {<<: *sd, n_learners: 3, refinement: *se}
          bagging_weak: {<<: *sd, n_learners: 3, refinement: *se}
          bigcnn_strong: {<<: *sd, n_learners: 3, epochs: 3}
          bigcnn_weak: {<<: *sd, n_learners: 3, epochs: 3}
        estimated_seconds: 9
      quick:
        seeds: 5
        params: {dda_strong: *qd, dda_weak: *qd, lpboost_strong: *qd, lpboost_weak: *qd, bagging_strong: *qd, bagging_weak: *qd, bigcnn_strong: *qd, bigcnn_weak: *qd}
        estimated_seconds: 165
      full: {seeds: 5, estimated_seconds: 730}
  baselines:
    kind: task
    description: "Baselines the thesis lacks, with the Table 6.9 learners of Tables 6.3/6.4: bagging and one CNN with 12 learners' parameters"
    algorithms: [bagging_t69, bigcnn_t69]
    envs: [cifar10-3v8, cifar10-3v2]
    thesis_ids: ["Tab 6.3", "Tab 6.4"]
    profiles:
      smoke: {seeds: 1, params: {bagging_t69: {<<: *sd, n_learners: 3}, bigcnn_t69: {<<: *sd, n_learners: 3}}, estimated_seconds: 8}
      quick: {seeds: 3, params: {bagging_t69: *qd, bigcnn_t69: *qd}, estimated_seconds: 140}
      full: {seeds: 10, estimated_seconds: 700}
  all_data:
    kind: task
    description: "The 'all training data' comparison (not in the thesis): DDA NL with refinement learners fitted on all of T, beside Tables 6.3/6.4"
    algorithms: [dda_nl_all]
    envs: [cifar10-3v8, cifar10-3v2]
    thesis_ids: ["Tab 6.3", "Tab 6.4"]
    profiles:
      smoke: {seeds: 1, params: {dda_nl_all: {<<: *sd, refinement_iters: 2}}, estimated_seconds: 6}
      quick: {seeds: 3, params: {dda_nl_all: *qd}, estimated_seconds: 110}
      full: {seeds: 10, estimated_seconds: 550}
  data_size:
    kind: task
    description: "Not in the thesis: DDA NL on Experiment B at the thesis's data size (10,000/2,000 images) in the quick profile, to tell what the reduced data does to Table 6.4's NL column (full: ll_nl is at this size already)"
    algorithms: [dda_nl]
    envs: [cifar10-3v2]
    thesis_ids: ["Tab 6.4"]
    profiles:
      # smoke: twice the smoke images, so that the report's side-by-side section is exercised
      smoke: {seeds: 1, params: {dda_nl: {n_train: 480, n_val: 240, refinement_iters: 2}}, estimated_seconds: 10}
      # measured on this machine, 2 jobs at a time: 103-129 s a run (10 refinement iterations)
      quick: {seeds: 5, estimated_seconds: 125}
  refine30:
    kind: task
    description: "Figures 6.3 (Experiment A) and 6.4 (Experiment B): misclassification, master objective and diversity over 30 fixed refinement iterations, NL and LL"
    algorithms: [dda_nl_30, dda_ll_30]
    envs: [cifar10-3v8, cifar10-3v2]
    thesis_ids: ["Fig 6.3", "Fig 6.4"]
    profiles:
      smoke: {seeds: 1, params: {dda_nl_30: {<<: *sd, refinement_iters: 3}, dda_ll_30: {<<: *sd, refinement_iters: 3}}, estimated_seconds: 6}
      quick: {seeds: 5, params: {dda_nl_30: *qd, dda_ll_30: *qd}, estimated_seconds: 90}
      full: {seeds: 3, estimated_seconds: 450}
