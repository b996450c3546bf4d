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

experiments:
  baselines:
    kind: rl
    description: SB3's SAC (thesis hyperparameters), TD3, DDPG and PPO on the five MuJoCo v4 tasks (Fig 3.4, Tab 3.3)
    algorithms: [sac, td3, ddpg, ppo]
    envs: [Hopper-v4, Ant-v4, HalfCheetah-v4, Walker2d-v4, Humanoid-v4]
    thesis_ids: ["Fig 3.4", "Tab 3.3"]
    profiles:
      # The whole pipeline in a few minutes: a few hundred steps, short episodes. Says nothing about the algorithms.
      smoke:
        seeds: 1
        total_timesteps: 600
        eval_freq: 300
        n_eval_episodes: 2
        final_eval_episodes: 2
        checkpoint_freq: 300
        max_episode_steps: 200
        hyperparams:
          sac: {learning_starts: 100}
          td3: {learning_starts: 100}
          ddpg: {learning_starts: 100}
          ppo: {n_steps: 200, batch_size: 50}
      # Reduced budget: 2 tasks, 2 seeds, 30k steps (3 % of the thesis's 1M): about 40 min on 2 cores.
      quick:
        seeds: 2
        envs: [Hopper-v4, HalfCheetah-v4]
        total_timesteps: 30000
        eval_freq: 2500
        n_eval_episodes: 5
        final_eval_episodes: 20
        checkpoint_freq: 10000
        hyperparams:
          sac: {learning_starts: 5000}
          td3: {learning_starts: 5000}
          ddpg: {learning_starts: 5000}
      # The thesis's protocol (3.5.2): 1M steps, 5 seeds, evaluation every 1000 steps; the best model
      # re-evaluated over 100 episodes (Table 3.3). Episodes per periodic evaluation are not stated: 10.
      full:
        seeds: 5
        total_timesteps: 1000000
        eval_freq: 1000
        n_eval_episodes: 10
        final_eval_episodes: 100
        checkpoint_freq: 50000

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
