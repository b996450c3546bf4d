# Chapter 7: Latent Space Boosting (Algorithm 7.1) against a single network, a network with the
# ensemble's parameter count, bagging and (on a binary pair) chapter 6's DDA. The thesis gives no
# numbers, data sets, architectures or budgets for this chapter (lines 3156-3234): every value
# below is this project's choice and says so. All methods are one task function,
# reproductions.ch7.task:run (its LSBJobParams dataclass lists and checks the fields).
#
# Budgets. smoke = a few hundred images, 2 epochs, 3 learners: the pipeline end to end in well
# under 2 minutes (it runs in the test suite). quick = 4,000 training / 1,000 validation / 2,000
# test images per problem, 15 epochs per learner, p = 4 initial learners and up to 8 in all,
# 5 runs per arm: 80 jobs, about 1.5-2 hours on 2 cores. full = all images (validation held out
# of the training split), 30 epochs, up to 12 learners, 5 runs; its estimated_seconds are the
# quick ones scaled by images x epochs x learners, not measured.
#
# estimated_seconds (one job, for --dry-run until records exist) come from single jobs timed on
# this project's 2-core x86_64 machine with torch 2.13 CPU, one torch thread, other work beside
# them (load average about 2): CIFAR-10 10-class, 2,000 training images, 10 epochs, p = 4 and 6
# learners: 39 s in all (17.6 s for the 4 initial learners on 500 images each, 7-8 s per diverse
# learner on its misclassified set). One epoch of 1,000 CIFAR-10 images costs 0.7 s for one
# learner and 2.0-2.4 s for the 8-learner-sized network (2.9x wider), 0.3 s and 1.5 s for
# Fashion-MNIST. The quick numbers below are scaled from these (4,000 images, 15 epochs); one
# quick LSB job on CIFAR-10 10-class (delta 1e-3, 4 + 4 learners) took 125 s.
chapter: ch7
title: "Latent Space Boosting (thesis chapter 7)"

envs:
  cifar10:
    label: "CIFAR-10, 10 classes"
    kwargs: {dataset: cifar10, n_train: 45000, n_val: 5000, n_test: 10000}
  fashion-mnist:
    # Debian's dataset-fashion-mnist (IDX files); scikit-learn's digits as a last resort (the
    # report names the data set actually used)
    label: "Fashion-MNIST, 10 classes"
    kwargs:
      candidates:
        - {dataset: fashion-mnist}
        - {dataset: digits}
      n_train: 55000
      n_val: 5000
      n_test: 10000
  cifar10-3v2:
    # chapter 6's Experiment B (cat vs bird, the hard pair), for the direct comparison with DDA;
    # validation images are held out of the pair's 10,000 training images, its 2,000 test
    # images are the test set
    label: "CIFAR-10 3 vs 2 (chapter 6, Experiment B)"
    kwargs: {dataset: cifar10, classes: [3, 2], n_train: 8000, n_val: 2000, n_test: 2000}

# One learner (extractor + head) for every method: two 3x3 convolutions (16, 32 channels, 2x2
# max-pooling) and a 32-unit latent layer, a linear head; the combination MLP has one hidden
# layer of 64 units. Not in the thesis ("the complexity of the transformers is arbitrary").
notes:
  learner: &learner {conv_layers: [16, 32], latent_dim: 32, epochs: 15, combiner_epochs: 20}
  quick_data: &qd {n_train: 4000, n_val: 1000, n_test: 2000}
  smoke_data: &sd {n_train: 200, n_val: 100, n_test: 100}
  smoke_learner: &sl {conv_layers: [8, 8], latent_dim: 8, epochs: 2, combiner_epochs: 2}
  full_learner: &fl {conv_layers: [16, 32], latent_dim: 32, epochs: 30, combiner_epochs: 30}

algorithms:
  lsb:
    entry: reproductions.ch7.task:run
    label: "LSB, δ > 0"
    # delta: the thesis gives none. With the plain squared norm of (7.3) over a learner's ~70k
    # extractor parameters, delta = 1e-3 makes the diversity term of the order of the
    # cross-entropy at a fresh initialisation.
    source: "Algorithm 7.1 with the diversity term (7.3); delta, p, sizes and architecture are ours"
    params: &lsb {method: lsb, delta: 1.0e-3, p: 4, max_learners: 8, learner: *learner}
  lsb_nodiv:
    entry: reproductions.ch7.task:run
    label: "LSB, δ = 0"
    source: "Algorithm 7.1 without the diversity term (the ablation)"
    params: &lsb0 {<<: *lsb, delta: 0.0}
  single:
    entry: reproductions.ch7.task:run
    label: "one learner"
    source: "not in the thesis: one extractor + head of the LSB architecture on all of T"
    params: &single {method: single, p: 4, max_learners: 8, learner: *learner}
  single_big:
    entry: reproductions.ch7.task:run
    label: "one wide CNN (ensemble's parameters)"
    source: "not in the thesis: the learner widened to the parameter count of an 8-extractor LSB ensemble"
    params: &big {method: single_big, p: 4, max_learners: 8, learner: *learner}
  bagging:
    entry: reproductions.ch7.task:run
    label: "bagging"
    source: "not in the thesis: 8 learners on uniform bootstrap samples, class probabilities averaged"
    params: &bag {method: bagging, p: 4, max_learners: 8, learner: *learner}
  dda:
    entry: reproductions.ch7.task:run
    label: "DDA NL (chapter 6)"
    source: "chapter 6's DDA NL at its table settings (Tables 6.8/6.9 learners, nu 0.2, (6.13) with eps 1e-3)"
    params: &dda
      method: dda
      dda: {variant: NL, learners: table_6_9, nu: 0.2, sigma: 0.2, generation_stop: relative,
            max_generation_iters: 10, refinement_iters: 10, stop_eps: 1.0e-3}

experiments:
  lsb_multiclass:
    kind: task
    description: "Algorithm 7.1 with (δ > 0) and without (δ = 0) the diversity term on CIFAR-10 and Fashion-MNIST, 10 classes"
    algorithms: [lsb, lsb_nodiv]
    envs: [cifar10, fashion-mnist]
    thesis_ids: ["Alg 7.1", "Sec 7.4 diversity", "Sec 7.4 accuracy per parameter", "Sec 7.4 verdict"]
    profiles:
      smoke:
        seeds: 1
        params:
          lsb: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          lsb_nodiv: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
        estimated_seconds: 6
      quick: {seeds: 5, params: {lsb: *qd, lsb_nodiv: *qd}, estimated_seconds: 95}
      full:
        seeds: 5
        params: {lsb: {max_learners: 12, learner: *fl}, lsb_nodiv: {max_learners: 12, learner: *fl}}
        estimated_seconds: 3100
  baselines_multiclass:
    kind: task
    description: "One learner, one wide CNN with the ensemble's parameters, and bagging on CIFAR-10 and Fashion-MNIST"
    algorithms: [single, single_big, bagging]
    envs: [cifar10, fashion-mnist]
    thesis_ids: ["Sec 7.4 accuracy per parameter", "Sec 7.4 verdict"]
    profiles:
      smoke:
        seeds: 1
        params:
          single: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          single_big: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          bagging: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
        estimated_seconds: 5
      quick: {seeds: 5, params: {single: *qd, single_big: *qd, bagging: *qd}, estimated_seconds: 125}
      full:
        seeds: 5
        params:
          single: {max_learners: 12, learner: *fl}
          single_big: {max_learners: 12, learner: *fl}
          bagging: {max_learners: 12, learner: *fl}
        estimated_seconds: 4100
  binary:
    kind: task
    description: "Every method, DDA included, on chapter 6's CIFAR-10 3 vs 2 pair"
    algorithms: [lsb, lsb_nodiv, single, single_big, bagging, dda]
    envs: [cifar10-3v2]
    thesis_ids: ["Alg 7.1", "Sec 7.4 diversity", "Sec 7.4 accuracy per parameter", "Sec 7.4 verdict"]
    profiles:
      smoke:
        seeds: 1
        params:
          lsb: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          lsb_nodiv: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          single: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          single_big: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          bagging: {<<: *sd, p: 2, max_learners: 3, learner: *sl}
          dda: {<<: *sd, dda: {variant: NL, learners: table_6_9, max_generation_iters: 1, refinement_iters: 1,
                               initial: {epochs: 2}, generation: {epochs: 2}, refinement: {epochs: 2}}}
        estimated_seconds: 5
      quick: {seeds: 5, params: {lsb: *qd, lsb_nodiv: *qd, single: *qd, single_big: *qd, bagging: *qd, dda: *qd}, estimated_seconds: 150}
      full:
        seeds: 5
        params:
          lsb: {max_learners: 12, learner: *fl}
          lsb_nodiv: {max_learners: 12, learner: *fl}
          single: {max_learners: 12, learner: *fl}
          single_big: {max_learners: 12, learner: *fl}
          bagging: {max_learners: 12, learner: *fl}
        estimated_seconds: 900
