# What the thesis reports in chapter 6, keyed by table or figure id. Line numbers refer to
# ../shared/thesis/000_0a4a8a1c6d10985b.txt. Values are [mean, std] over the thesis's runs
# (misclassified counts out of 10,000 training and 2,000 validation images; times in seconds on
# an i7-1165G7, TensorFlow 2.3, GUROBI 9.5.1, line 2889). Nothing here is a result of this project.
sizes: {n_train: 10000, n_val: 2000}
"Tab 6.1":
  caption: Fixed (5 iterations) vs relative stopping of the generation phase, one iteration after it
  lines: 2908-2920
  runs: 20
  instance: not stated (we read Experiment A, 3 vs 8)
  values:
    fix5: {inactive_frac: [0.49, 0.15], iterations: [5, 0], misclassified_train: [2084, 949], misclassified_val: [335, 184]}
    relative: {inactive_frac: [0.29, 0.23], iterations: [2.6, 0.66], misclassified_train: [2271, 1064], misclassified_val: [649, 461]}
  statements:
    - "A relative criterion has a relatively smaller number of inactive columns than a fixed number of 5 iterations (line 2912)."
    - "With more iterations the result generalizes better, with an improvement factor of approximately two (line 2912)."
"Tab 6.2":
  caption: DDA with and without the generation phase, CIFAR-10 3 vs 2
  lines: 2922-2937
  runs: 10
  values:
    initial: {misclassified_train: [4882, 303], misclassified_val: [978, 54]}
    without: {misclassified_train: [3024, 1511], misclassified_val: [723, 200], time_s: [205.84, 177.15]}
    with: {misclassified_train: [1607, 772], misclassified_val: [576, 34], time_s: [412.22, 234.26]}
  statements:
    - "The generation phase lowers the validation misclassification from 723 to 576 on average; the computational time is doubled (line 2922)."
"Tab 6.3":
  caption: LL vs NL, CIFAR-10 3 vs 8 (Experiment A)
  lines: 2941-2951
  runs: 10
  values:
    initial: {misclassified_train: [3283, 1342], misclassified_val: [654, 267]}
    LL: {misclassified_train: [1924, 767], misclassified_val: [389, 146], time_s: [65.21, 40.61]}
    NL: {misclassified_train: [840, 274], misclassified_val: [194, 49], time_s: [51.53, 20.85]}
"Tab 6.4":
  caption: LL vs NL, CIFAR-10 3 vs 2 (Experiment B)
  lines: 2957-2965
  runs: 10
  values:
    initial: {misclassified_train: [4661, 312], misclassified_val: [933, 60]}
    LL: {misclassified_train: [4248, 642], misclassified_val: [861, 124], time_s: [717.19, 717]}
    NL: {misclassified_train: [1607, 772], misclassified_val: [576, 34], time_s: [412.22, 234.26]}
  statements:
    - "In both cases the nonlinear loss variant leads to fewer misclassifications (line 2951)."
    - "Table 6.4's NL column is identical to Table 6.2's 'with generation phase' column."
"Tab 6.5":
  caption: "Experiment B, nu varied, 5 runs"
  lines: 2969-2980
  runs: 5
  values:  # nu: misclassified train, val, total time
    "0.1": {misclassified_train: [2380, 908], misclassified_val: [625, 72], time_s: [254.27, 227.60]}
    "0.4": {misclassified_train: [2520, 862], misclassified_val: [592, 114], time_s: [134.47, 77.12]}
    "0.5": {misclassified_train: [2061, 486], misclassified_val: [511, 52], time_s: [138.88, 93.65]}
    "0.6": {misclassified_train: [2324, 163], misclassified_val: [510, 26], time_s: [112.93, 63.15]}
    "0.7": {misclassified_train: [2273, 132], misclassified_val: [502, 24], time_s: [135.25, 49.40]}
    "0.8": {misclassified_train: [3828, 670], misclassified_val: [787, 112], time_s: [236.41, 227.02]}
    "1.0": {misclassified_train: [4365, 442], misclassified_val: [874, 78], time_s: [94.87, 29.49]}
  statements:
    - "Validation misclassification is lowest for nu in 0.5-0.7 (502-511), against 592-874 elsewhere (table)."
"Tab 6.6":
  caption: Highest base-learner and ensemble accuracy (%), strong learners (Table 6.10), nu = 0.5
  lines: 2982-2994
  runs: 5
  values:  # per run: [best learner train, best learner val, ensemble train, ensemble val]
    - [94.16, 78.80, 96.80, 82.00]
    - [94.33, 78.20, 94.91, 78.65]
    - [95.08, 79.25, 95.47, 79.45]
    - [95.25, 78.65, 95.48, 78.65]
    - [74.68, 73.60, 75.05, 77.40]
  statements:
    - "The strong base learners have an average validation accuracy of 77.7 % over five runs (line 2994)."
"Tab 6.7":
  caption: Highest base-learner and ensemble accuracy (%), weak learners (Table 6.10), nu = 0.5
  lines: 2994-3004
  runs: 5
  values:
    - [71.44, 71.6, 81.8, 79.3]
    - [74.41, 73.2, 83.37, 78.65]
    - [73.38, 73.35, 83.7, 78.4]
    - [73.15, 70.65, 84.08, 79.85]
    - [75.25, 73.55, 82.54, 78.45]
  statements:
    - "The weak base learners have an average validation accuracy of 72.47 % over five runs (line 2994)."
    - "The results in Table (6.6) and (6.7) show that the generated ensemble models have the potential to reach an accuracy which is significantly better than the accuracy of the individual base learners (line 3020)."
"Tab 6.8":
  caption: DECOLEARN meta-parameters
  lines: 3031-3041
  values: {nu: 0.2, generation_model: CNN, refinement_model: CNN, combining: Averaging, active_threshold: 0.0, sigma: 0.2}
"Tab 6.9":
  caption: Base learners of the NL/LL comparison (generation | refinement)
  lines: 3049-3066
  values:
    generation: {architecture: VGG, learning_rate: 1.0e-3, loss: "BCE/LL", activation: tanh, last_activation: tanh, batch_size: 50, epochs: 5, conv_layers: [32, 32, 16], filter_size: [2, 2], pool_size: [2, 2], fc_layers: [8, 1]}
    refinement: {architecture: VGG, learning_rate: 1.0e-3, loss: "BCE/LL", activation: tanh, last_activation: tanh, batch_size: 50, epochs: 8, conv_layers: [32, 32, 16], filter_size: [2, 2], pool_size: [2, 2], fc_layers: [8, 1]}
"Tab 6.10":
  caption: Strong and weak base learners (generation and refinement identical)
  lines: 3070-3085
  values:
    strong: {architecture: VGG, learning_rate: 1.0e-3, loss: BCE, activation: tanh, last_activation: sigmoid, batch_size: 25, epochs: 7, conv_layers: [64, 32, 32], filter_size: [2, 2], pool_size: [2, 2], fc_layers: [15, 1]}
    weak: {architecture: VGG, learning_rate: 1.0e-3, loss: BCE, activation: tanh, last_activation: relu, batch_size: 25, epochs: 7, conv_layers: [64, 32, 32], filter_size: [2, 2], pool_size: [2, 2], fc_layers: [15, 1]}
"Fig 6.1":
  caption: Learner weights at the end of the generation phase and one iteration later, CIFAR-10
  lines: 2898-2902
  statements:
    - "In the best case, the generated columns remain active in the refinement phase. This is illustrated when running the DDA generation phase on an instance of CIFAR-10, where after 2 iterations the phase ends and all generated base learners stay active, see Figure 6.1 (line 2898)."
"Fig 6.2":
  caption: Weights of six generated learners and one iteration later, MNIST
  lines: 2898, 2906
  statements:
    - "Four out of six learners generated in the generation phase have zero weight in the next phase."
"Fig 6.3":
  caption: "Misclassification, master objective and average diversity per iteration, NL and LL (text: Experiment A; caption: Experiment B)"
  lines: 2953, 3091-3119
  statements:
    - "The misclassification goes down fast with the nonlinear loss (line 2953)."
"Fig 6.4":
  caption: 30 fixed refinement iterations, Experiment B, NL and LL
  lines: 2967, 3121-3152
  statements:
    - "LL stops improving after the sixth iteration; NL keeps improving with more learners (line 2967)."
    - "Interestingly, the average diversity has the same tendency as illustrated in Figures 6.4e and 6.4f (line 2967)."
    - "Experiments with this variant [NL] reveal a correlation between generalization error and a broader definition of ensemble diversity (line 3016); model diversity as defined by [125], seems to be correlated to the generalization error (line 3024); the generalization error decreases as diversity increases (line 2553)."
