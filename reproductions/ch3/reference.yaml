# What the thesis reports in chapter 3, keyed by table or figure id. Line numbers refer to
# ../shared/thesis/000_0a4a8a1c6d10985b.txt. Nothing here is a result of this project.
"Tab 3.3":
  caption: Average performance over 100 runs of the best models in the training runs (C-DSAC, 1M steps)
  lines: 2195-2206
  values:  # mean, std over 100 episodes; "Target" and "Online" are the thesis's labels
    Hopper-v4: {target: [3352, 97]}
    Ant-v4: {target: [4375, 299], online: [5376, 79]}
    Humanoid-v4: {target: [5715, 255]}
    HalfCheetah-v4: {target: [9124, 309], online: [10023, 228]}
    Walker2d-v4: {target: [4808, 223]}
"Fig 3.4":
  caption: Learning curves, C-DSAC (1M steps) vs SAC, DDPG, PPO, SQL, TD3; mean ± std over 5 seeds
  lines: 2178-2190, 2208-2230
  statements:
    - id: humanoid
      text: "On Humanoid-v4 C-DSAC clearly outperforms SAC and reaches an average reward of about 5730, a value SAC reaches only after about 4M steps."
      value: {env: Humanoid-v4, algorithm: cdsac, metric: final_eval_return, approx: 5730}
    - id: hopper
      text: "C-DSAC and SAC reach the same average rollout on Hopper-v4, C-DSAC considerably faster."
    - id: walker
      text: "On Walker2d-v4 C-DSAC attains higher mean rewards than SAC, with greater stochasticity."
    - id: ant
      text: "Ant-v4 is the least stable; still C-DSAC outperforms SAC."
    - id: halfcheetah
      text: "On HalfCheetah-v4 C-DSAC ends below 10,000 and is outperformed by SAC."
      value: {env: HalfCheetah-v4, algorithm: cdsac, metric: final_eval_return, below: 10000}
"Fig 3.5":
  caption: SAC rebuilt from the C-DSAC code on HalfCheetah-v4, 5 runs
  lines: 2240-2246
  statements:
    - id: sac_from_cdsac
      text: "SAC based on the C-DSAC code reaches slightly above 3000 after 1M steps, against over 10,000 for the original SAC."
      value: {env: HalfCheetah-v4, algorithm: sac_cdsac_code, metric: final_eval_return, approx: 3000}
"Tab 3.1":
  caption: C-DSAC hyperparameters (shared, SAC, C-DSAC rows)
  lines: 2148-2170
"Tab 3.2":
  caption: "Environment-specific entropy coefficient α: 0.2, Humanoid-v4 0.05"
  lines: 2172-2180
"Fig 3.1":
  caption: ∂C/∂Q for varying σ in [σ_min, σ_max]
  lines: 2085-2100
"Fig 3.2":
  caption: ΔΨ for varying σ in [σ_min, σ_max]
  lines: 2120-2130
"Fig 3.3":
  caption: The five MuJoCo environments
  lines: 2208
"Tab 2.1":
  caption: Baselines and targets of the simple K = 2 GMM network (inp → 10 → out), Figure 2.2
  lines: 1596-1604
"Tab 2.2":
  caption: Baselines and targets of the complex K = 2 GMM network (inp → 256 → 256 → out), Figure 2.3
  lines: 1606-1612
"Fig 2.2":
  caption: Simple GMM network fitted to high- and low-variance targets; CDFs and kernel means per iteration
  lines: 1580-1592
  statements:
    - id: simple_fits
      text: "The simple approximator fits the targets almost perfectly; the kernel means converge to the target means, slowly."
"Fig 2.3":
  caption: Complex GMM network (2 × 256) fitted to the targets
  lines: 1592-1594
  statements:
    - id: complex_fails
      text: "The complex approximator does not sufficiently learn the high-variance target means; predicted and target variances differ markedly."
