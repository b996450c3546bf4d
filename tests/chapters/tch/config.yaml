# A tiny chapter for the harness's own tests: Pendulum-v1, a few hundred steps per job.
chapter: tch
title: Harness test chapter
envs:
  Pendulum-v1: {label: Pendulum}
  digits-1v7: {label: "digits 1 vs 7", kwargs: {pos: 1, neg: 7}}
  FailingPendulum-v0: {label: "Pendulum that raises at step 150", entry_point: "tests.failing_env:FailingPendulum"}
  NaNPendulum-v0: {label: "Pendulum whose rewards turn NaN at step 150", entry_point: "tests.failing_env:NaNRewardPendulum"}
algorithms:
  sac:
    algo: sac
    hyperparams: {learning_starts: 100, batch_size: 32, policy_kwargs: {net_arch: [32, 32]}}
  td3:
    algo: td3
    hyperparams: {learning_starts: 100, batch_size: 32, action_noise: {type: normal, sigma: 0.1}, policy_kwargs: {net_arch: [32, 32]}}
  cdsac:
    algo: cdsac
    hyperparams: {learning_starts: 100, batch_size: 32, ent_coef: 0.2, policy_kwargs: {net_arch: [32, 32]}}
  td3_term:
    algo: td3
    hyperparams: {learning_starts: 100, batch_size: 32, action_noise: {type: normal, sigma: 0.1}, policy_kwargs: {net_arch: [32, 32]}}
  logreg:
    entry: "tests.task_fn:fit"
    params: {lr: 0.5}
  logreg_failing:
    entry: "tests.task_fn:fit"
    params: {fail: true}
  ppo:
    algo: ppo
    hyperparams: {n_steps: 128, batch_size: 32, n_epochs: 2, policy_kwargs: {net_arch: [32, 32]}}
  ppo_norm:
    algo: ppo
    hyperparams: {n_steps: 128, batch_size: 32, n_epochs: 2, policy_kwargs: {net_arch: [32, 32]}}
    normalize: {norm_obs: true, norm_reward: true, clip_obs: 5.0}
  ppo_norm_reward:
    algo: ppo
    hyperparams: {n_steps: 128, batch_size: 32, n_epochs: 2, policy_kwargs: {net_arch: [32, 32]}}
    normalize: {norm_obs: false, norm_reward: true}
experiments:
  basic:
    kind: rl
    description: two algorithms, two seeds
    algorithms: [sac, ppo]
    envs: [Pendulum-v1]
    profiles:
      smoke: {seeds: 2, total_timesteps: 400, eval_freq: 200, n_eval_episodes: 1, final_eval_episodes: 1, checkpoint_freq: 200, max_episode_steps: 100}
  resume:
    kind: rl
    description: a short job and a long one, to be killed part-way
    algorithms: [sac, td3]
    envs: [Pendulum-v1]
    profiles:
      smoke:
        seeds: 1
        total_timesteps: 2500
        eval_freq: 250
        n_eval_episodes: 1
        checkpoint_freq: 500
        max_episode_steps: 100
        hyperparams: {sac: {learning_starts: 2400}}
  failing:
    kind: rl
    description: one job that raises, one that doesn't
    algorithms: [sac]
    envs: [FailingPendulum-v0, Pendulum-v1]
    profiles:
      smoke: {seeds: 1, total_timesteps: 300, eval_freq: 150, n_eval_episodes: 1, checkpoint_freq: 300, max_episode_steps: 100}
  diverging:
    kind: rl
    description: C-DSAC on rewards that turn NaN, so that its loss diverges
    algorithms: [cdsac]
    envs: [NaNPendulum-v0]
    profiles:
      smoke: {seeds: 1, total_timesteps: 400, eval_freq: 100, n_eval_episodes: 1, checkpoint_freq: 400, max_episode_steps: 100}
  task:
    kind: task
    description: a supervised task job (logistic regression on a digits pair)
    algorithms: [logreg, logreg_failing]
    envs: [digits-1v7]
    profiles:
      smoke: {seeds: 2, params: {logreg: {epochs: 4}}, estimated_seconds: 2}
  normalize:
    kind: rl
    description: PPO on VecNormalize-wrapped envs, checkpointed part-way; rewards only normalized
    algorithms: [ppo_norm, ppo_norm_reward]
    envs: [Pendulum-v1]
    profiles:
      smoke: {seeds: 1, total_timesteps: 512, eval_freq: 128, n_eval_episodes: 1, final_eval_episodes: 1, checkpoint_freq: 256, max_episode_steps: 100}
  ray_term:
    kind: rl
    description: a job whose worker is asked to stop (SIGTERM) part-way, as a node shutting down would
    algorithms: [td3_term]
    envs: [Pendulum-v1]
    profiles:
      smoke: {seeds: 1, total_timesteps: 600, eval_freq: 200, n_eval_episodes: 1, checkpoint_freq: 200, max_episode_steps: 100}
