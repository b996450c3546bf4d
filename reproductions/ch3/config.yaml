# Chapter 3: C-DSAC against SAC and the other SB3 baselines on the MuJoCo v4 tasks.
# Every value that the thesis states is marked with its table; every other value names its source.
chapter: ch3
title: "C-DSAC: distributional soft actor-critic with the Cramér distance (thesis chapter 3)"

envs:
  Hopper-v4: {label: Hopper}
  # The thesis gives Ant-v4 a 111-dimensional state (3.5.2): gymnasium's Ant-v4 has that only with
  # contact forces in the observation (27 without).
  Ant-v4: {label: Ant, kwargs: {use_contact_forces: true}}
  HalfCheetah-v4: {label: HalfCheetah}
  Walker2d-v4: {label: Walker2d}
  Humanoid-v4: {label: Humanoid}

algorithms:
  cdsac:
    algo: cdsac
    label: C-DSAC
    source: >-
      Table 3.1 (shared and C-DSAC rows: critic (256, 255), actor (256, 256), σ in [0.01, 1000]) and Table 3.2
      (fixed α: 0.2, Humanoid 0.05); the closed-form Cramér loss. learning_starts as for SAC (not stated).
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1
      ent_coef: 0.2
      learning_starts: 10000
      cramer: closed
      sigma_min: 0.01
      sigma_max: 1000.0
      policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 255]}}
    env_hyperparams:
      Humanoid-v4: {ent_coef: 0.05}
  cdsac_grid:
    algo: cdsac
    label: C-DSAC (grid loss)
    source: As C-DSAC, with the thesis's numerical Cramér loss (31 grid points over ±15σ, Table 3.1).
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1
      ent_coef: 0.2
      learning_starts: 10000
      cramer: grid
      grid_points: 31
      grid_bound: 15.0
      sigma_min: 0.01
      sigma_max: 1000.0
      policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 255]}}
    env_hyperparams:
      Humanoid-v4: {ent_coef: 0.05}
  cdsac_auto:
    algo: cdsac
    label: C-DSAC (auto α)
    source: As C-DSAC, with SAC's automatic entropy tuning (target entropy −dim A), the thesis's future work (3.6).
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1
      ent_coef: auto
      learning_starts: 10000
      cramer: closed
      policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 255]}}
  sac_cdsac_code:
    algo: cdsac
    label: SAC from the C-DSAC code
    source: >-
      Thesis 3.5.3: the C-DSAC implementation switched back to SAC (scalar critics with last hidden layer 256,
      squared-error loss), hyperparameters of Table 3.1's SAC rows.
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1
      ent_coef: 0.2
      learning_starts: 10000
      distributional: false
      policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 256]}}
  tqc:
    algo: tqc
    label: TQC
    source: >-
      sb3-contrib's TQC (Kuznetsov et al., 2020; not in the thesis) with its defaults, as rl-baselines3-zoo uses
      them for MuJoCo (2 critics × 25 quantiles, 2 dropped per critic, automatic α, (256, 256) networks), and
      the shared rows of Table 3.1.
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1
      ent_coef: auto
      learning_starts: 10000
      top_quantiles_to_drop_per_net: 2
      policy_kwargs: {net_arch: [256, 256], n_critics: 2, n_quantiles: 25}
  sac:
    algo: sac
    label: SAC
    source: >-
      Table 3.1 (shared and SAC rows) and Table 3.2 (fixed entropy coefficient: 0.2, Humanoid 0.05).
      learning_starts (uniform random actions before learning) is not stated in the thesis: 10000, as in
      rl-baselines3-zoo's MuJoCo SAC settings.
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1
      ent_coef: 0.2
      learning_starts: 10000
      policy_kwargs: {net_arch: [256, 256], activation_fn: relu}
    env_hyperparams:
      Humanoid-v4: {ent_coef: 0.05}
  td3:
    algo: td3
    label: TD3
    source: >-
      Fujimoto et al. (2018), as in rl-baselines3-zoo hyperparams/td3.yml (MuJoCo entries): lr 1e-3, batch 100,
      net (400, 300), Gaussian exploration noise 0.1, 10000 random start steps; one gradient step per env step
      as in the paper (the zoo's 1000/1000 train_freq/gradient_steps is a speed trick).
    hyperparams:
      learning_rate: 1.0e-3
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 100
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      learning_starts: 10000
      policy_delay: 2
      target_policy_noise: 0.2
      target_noise_clip: 0.5
      action_noise: {type: normal, sigma: 0.1}
      policy_kwargs: {net_arch: [400, 300]}
  ddpg:
    algo: ddpg
    label: DDPG
    source: >-
      rl-baselines3-zoo hyperparams/ddpg.yml MuJoCo settings (the "our DDPG" of Fujimoto et al. 2018):
      lr 1e-3, batch 100, net (400, 300), Gaussian exploration noise 0.1, 10000 random start steps.
    hyperparams:
      learning_rate: 1.0e-3
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 100
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      learning_starts: 10000
      action_noise: {type: normal, sigma: 0.1}
      policy_kwargs: {net_arch: [400, 300]}
  ppo:
    algo: ppo
    label: PPO
    source: >-
      Schulman et al. (2017) MuJoCo settings, which are SB3's PPO defaults (written out here): 2048 steps per
      rollout, minibatch 64, 10 epochs, lr 3e-4, GAE 0.95, clip 0.2, (64, 64) tanh networks. No observation or
      reward normalisation, in line with the thesis's choice of no code-level optimisations (3.5); rl-zoo's tuned
      PPO (VecNormalize) would score higher.
    hyperparams:
      n_steps: 2048
      batch_size: 64
      n_epochs: 10
      learning_rate: 3.0e-4
      gamma: 0.99
      gae_lambda: 0.95
      clip_range: 0.2
      ent_coef: 0.0
      vf_coef: 0.5
      max_grad_norm: 0.5
      policy_kwargs: {net_arch: {pi: [64, 64], vf: [64, 64]}, activation_fn: tanh}
  crossq:
    algo: crossq
    label: CrossQ
    source: >-
      Bhatt et al. (ICLR 2024, not in the thesis), sb3-contrib 2.9.2's CrossQ with rl-baselines3-zoo's MuJoCo
      settings (hyperparams/crossq.yml at commit 208b6fdf, the v4 entries): lr 1e-3, buffer 1e6, 5000 random
      start steps, policy delay 3, actor (256, 256), critics (2048, 2048) (the paper's width), and sb3-contrib's
      defaults otherwise: batch 256, γ 0.99, automatic α, no target networks, batch renormalisation (momentum
      0.01, 100k warm-up steps), Adam β1 0.5. One gradient step per env step, as in the paper.
    hyperparams:
      learning_rate: 1.0e-3
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      train_freq: 1
      gradient_steps: 1
      ent_coef: auto
      learning_starts: 5000
      policy_delay: 3
      policy_kwargs: {net_arch: {pi: [256, 256], qf: [2048, 2048]}}
  dsact:
    algo: dsact
    label: DSAC-T
    source: >-
      Duan et al., "Distributional Soft Actor-Critic with Three Refinements" (arXiv 2310.05858), with the DSAC-T
      repository's MuJoCo settings (Jingliang-Duan/DSAC-v2, example_train/dsacv2_mlp_hopper_offserial.py at
      commit 81cc1a42): three GELU layers of 256 for actor and critics, lr 1e-4 (actor and critics) and 3e-4
      (α, learned), τ 0.005, policy delay 2, batch 256, 10000 start steps; ξ = 3b, ε_ω = ε_σ = 0.1, τ_b = τ
      (dsac_v2.py). γ 0.99 and buffer 1e6 as the shared rows of Table 3.1 (that example uses γ 0.999 and a
      buffer of 1e6). Run at 1 env step : 1 gradient step like every other row; DSAC-T's own examples collect
      20 env steps per gradient step (sample_batch_size 20, sample_interval 1).
    hyperparams:
      learning_rate: 1.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 256
      tau: 0.005
      train_freq: 1
      gradient_steps: 1
      ent_coef: auto
      ent_coef_learning_rate: 3.0e-4
      learning_starts: 10000
      policy_delay: 2
      clip_multiplier: 3.0
      epsilon_omega: 0.1
      epsilon_sigma: 0.1
      policy_kwargs: {net_arch: [256, 256, 256], activation_fn: gelu}
  sql:
    algo: sql
    label: SQL
    source: >-
      Haarnoja et al. (2017), "Reinforcement Learning with Deep Energy-Based Policies", the SQL curve of the SAC
      paper (Haarnoja et al. 2018, Fig. 1) that the thesis's Fig 3.4 shows; the SAC paper's text gives no SQL
      settings, so these are the SQL authors' MuJoCo settings (haarnoja/softqlearning, examples/mujoco_all_sql.py
      at commit 046df5f5): lr 3e-4 for both networks, batch 128, γ 0.99, (128, 128) networks, 16 uniform actions
      for the soft value, 16 SVGD particles of which half are moved, the target Q copied every 1000 gradient
      steps, one gradient step per env step, reward scale 30 (Hopper, HalfCheetah), 10 (Walker2d), 300 (Ant),
      100 (Humanoid, there rllab's). Learning starts after 1000 steps (their min_pool_size; here uniform random
      actions rather than the initial sampler's). Their HalfCheetah buffer of 1e7 is the same as 1e6 in 1M steps.
    hyperparams:
      learning_rate: 3.0e-4
      gamma: 0.99
      buffer_size: 1000000
      batch_size: 128
      tau: 1.0
      train_freq: 1
      gradient_steps: 1
      target_update_interval: 1000
      learning_starts: 1000
      reward_scale: 30.0
      value_n_particles: 16
      kernel_n_particles: 16
      kernel_update_ratio: 0.5
      policy_kwargs: {net_arch: [128, 128], activation_fn: relu}
    env_hyperparams:
      Walker2d-v4: {reward_scale: 10.0}
      Ant-v4: {reward_scale: 300.0}
      Humanoid-v4: {reward_scale: 100.0}

experiments:
  matrix:
    kind: rl
    description: C-DSAC against SB3's SAC (thesis hyperparameters), TD3, DDPG, PPO, TQC, CrossQ, DSAC-T and SQL on the five MuJoCo v4 tasks (Fig 3.4, Tab 3.3)
    algorithms: [cdsac, sac, td3, ddpg, ppo, tqc, crossq, dsact, sql]
    envs: [Hopper-v4, Ant-v4, HalfCheetah-v4, Walker2d-v4, Humanoid-v4]
    thesis_ids: ["Fig 3.4", "Tab 3.3"]
    profiles:
      # The whole pipeline in a few minutes: a few hundred steps, short episodes. Says nothing about the algorithms.
      smoke: &smoke
        seeds: 1
        total_timesteps: 400
        eval_freq: 200
        n_eval_episodes: 1
        final_eval_episodes: 1
        checkpoint_freq: 200
        max_episode_steps: 100
        eval_hooks: ["harness.overestimation:eval_hook", "reproductions.ch3.psi:eval_hook"]
        hyperparams:
          cdsac: {learning_starts: 200}
          sac: {learning_starts: 200}
          td3: {learning_starts: 200}
          ddpg: {learning_starts: 200}
          ppo: {n_steps: 200, batch_size: 50}
          tqc: {learning_starts: 200}
          # the quick profile's (256, 256) critics, not the paper's 2048: 200 learning steps of the paper's
          # width took 150-180 s a job on the reference machine, most of the smoke's time, for nothing
          # the smoke checks
          crossq: {learning_starts: 200, policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 256]}}}
          dsact: {learning_starts: 200}
          sql: {learning_starts: 200}
        # CrossQ at (256, 256) critics (the table's rate is the paper's width)
        estimated_steps_per_s: {crossq: 45}
      # Reduced budget: C-DSAC against SAC on two tasks (Hopper, where the thesis has C-DSAC faster, and
      # HalfCheetah, where it has SAC ahead), 3 seeds, 50k steps (5 % of the thesis's 1M).
      # The peers CrossQ, DSAC-T and SQL beside them (issue 14), with two changes for the budget: learning
      # starts at 5000 steps for all (as C-DSAC and SAC here; DSAC-T's own 10000 halved like theirs), and
      # CrossQ's critics 256 x 256 instead of the paper's 2048 x 2048, whose update costs about 60x SAC's
      # critic arithmetic (a 50k-step run would take most of a day on one core). Its batch
      # renormalisation stays in its 100k-step warm-up throughout these 50k steps.
      # Every baseline the chapter names (issue 36): TD3, DDPG, PPO and TQC on their settings above (cited in
      # each algorithm's source), learning starting at 5000 steps like the rest of this profile (PPO has no
      # random start).
      quick:
        seeds: 3
        algorithms: [cdsac, sac, td3, ddpg, ppo, tqc, crossq, dsact, sql]
        envs: [Hopper-v4, HalfCheetah-v4]
        total_timesteps: 50000
        eval_freq: 2500
        n_eval_episodes: 5
        final_eval_episodes: 20
        checkpoint_freq: 10000
        # Overestimation (critic estimate against the return obtained) every 4th evaluation.
        eval_hooks: ["harness.overestimation:eval_hook", "reproductions.ch3.psi:eval_hook"]
        eval_hook_every: 4
        hyperparams:
          cdsac: {learning_starts: 5000}
          sac: {learning_starts: 5000}
          crossq: {learning_starts: 5000, policy_kwargs: {net_arch: {pi: [256, 256], qf: [256, 256]}}}
          dsact: {learning_starts: 5000}
          sql: {learning_starts: 1000}
          td3: {learning_starts: 5000}
          ddpg: {learning_starts: 5000}
          tqc: {learning_starts: 5000}
      # One claim decided on a 2-core machine (3.5.2: "although C-DSAC and SAC reach the same average
      # rollout in the Hopper-v4 environment, C-DSAC does so considerably faster"): C-DSAC and SAC on
      # Hopper-v4 with the thesis's 5 seeds and its hyperparameters (learning_starts 10000 as in full),
      # 300k of the thesis's 1M steps. Evaluation every 5000 steps over 10 episodes (the full profile's
      # episodes; every 5000 rather than every 1000 keeps the sweep inside 12 CPU-hours: at the measured
      # ~85-95 steps/s a run is about 1 h of training plus about 5 min of evaluation). The best model is
      # re-evaluated over 100 episodes (Table 3.3).
      # Humanoid-v4 beside it (issue 36), on the same protocol: the thesis's headline ("C-DSAC clearly
      # outperforms SAC" on Humanoid, about 5730 at 1M steps, line 2194) judged by its lead at 300k steps.
      medium:
        seeds: 5
        algorithms: [cdsac, sac]
        envs: [Hopper-v4, Humanoid-v4]
        total_timesteps: 300000
        eval_freq: 5000
        n_eval_episodes: 10
        final_eval_episodes: 100
        checkpoint_freq: 25000
        # Overestimation and Ψ-vs-σ samples every 4th evaluation (every 20k steps).
        eval_hooks: ["harness.overestimation:eval_hook", "reproductions.ch3.psi:eval_hook"]
        eval_hook_every: 4
      # The thesis's protocol (3.5.2): 1M steps, 5 seeds, evaluation every 1000 steps; the best model
      # re-evaluated over 100 episodes (Table 3.3). Episodes per periodic evaluation are not stated: 10.
      full: &full
        seeds: 5
        total_timesteps: 1000000
        eval_freq: 1000
        n_eval_episodes: 10
        final_eval_episodes: 100
        checkpoint_freq: 50000
        eval_hooks: ["harness.overestimation:eval_hook", "reproductions.ch3.psi:eval_hook"]
        eval_hook_every: 25
  fig_3_5:
    kind: rl
    description: SAC rebuilt from the C-DSAC code on HalfCheetah (Fig 3.5); SB3's SAC comes from the matrix
    algorithms: [sac_cdsac_code]
    envs: [HalfCheetah-v4]
    thesis_ids: ["Fig 3.5"]
    profiles:
      smoke:
        <<: *smoke
        hyperparams: {sac_cdsac_code: {learning_starts: 200}}
      quick:
        seeds: 3
        total_timesteps: 50000
        eval_freq: 2500
        n_eval_episodes: 5
        final_eval_episodes: 0
        checkpoint_freq: 10000
        hyperparams: {sac_cdsac_code: {learning_starts: 5000}}
      full: *full
  ablations:
    kind: rl
    description: C-DSAC with the thesis's grid loss and with automatic α, against C-DSAC of the matrix
    algorithms: [cdsac_grid, cdsac_auto]
    envs: [Hopper-v4, Ant-v4, HalfCheetah-v4, Walker2d-v4, Humanoid-v4]
    profiles:
      smoke:
        <<: *smoke
        envs: [Hopper-v4]
        hyperparams: {cdsac_grid: {learning_starts: 200}, cdsac_auto: {learning_starts: 200}}
      quick:
        seeds: 2
        envs: [Hopper-v4]
        total_timesteps: 50000
        eval_freq: 2500
        n_eval_episodes: 5
        final_eval_episodes: 0
        checkpoint_freq: 10000
        hyperparams: {cdsac_grid: {learning_starts: 5000}, cdsac_auto: {learning_starts: 5000}}
      full: *full

normalisation:
  method: >-
    normalised score = (score - random) / (thesis - random): 0 is the uniform random policy, 1 is the thesis's
    best C-DSAC model of Table 3.3 (the "Target" value).
  random:
    # measured with: python -m reproductions.ch3.random_scores --episodes 100 --seed 0 (uniform random actions)
    Hopper-v4: 19.4
    Ant-v4: -62.7
    HalfCheetah-v4: -286.5
    Walker2d-v4: 2.7
    Humanoid-v4: 118.8
  thesis: {Hopper-v4: 3352, Ant-v4: 4375, HalfCheetah-v4: 9124, Walker2d-v4: 4808, Humanoid-v4: 5715}
