# What the thesis says about Latent Space Boosting (chapter 7), keyed by id. Line numbers refer
# to ../shared/thesis/000_0a4a8a1c6d10985b.txt. The chapter reports no numbers, data sets,
# architectures, delta or run counts; nothing here is a result of this project.
"Alg 7.1":
  caption: "Latent Space Boosting: p extractors on a partition of T, a combination MLP on their latent features, then diverse extractors on the misclassified set"
  lines: 3194-3224
  values: null
  statements:
    - "Base learners are intentionally overfitted on a subset of the training data (line 3167)."
    - "Each round fits a new base learner on the misclassified points with the diversity term -delta ||w_bar(G) - w||^2 (7.3), then refits the combination MLP (7.4)."
"Sec 7.4 accuracy per parameter":
  caption: "Efficiency: the ratio between accuracy and model complexity (total parameters of base learners and classifier)"
  lines: 3167
  values: null
  statements:
    - "Efficiency is defined to be the ratio between accuracy and model complexity; complexity is approximated by the total number of base and classifier model parameters (line 3167)."
"Sec 7.4 diversity":
  caption: "The diversity term of (7.3)"
  lines: 3158, 3218
  values: null
  statements:
    - "To further improve the accuracy of the ensemble, the training loss function is augmented with an additional diversity term (line 3158)."
"Sec 7.4 verdict":
  caption: "The chapter's conclusion"
  lines: 3226-3232
  values: null
  statements:
    - "Numerical experiments indicate that the proposed method results in a slight reduction in empirical generalization loss (line 3230)."
    - "The improvement is marginal at best, and the performance gains are insufficient to justify the additional computational complexity introduced by each base learner (line 3230)."
    - "Latent Space Boosting should be regarded primarily as an academic exercise (line 3232)."
