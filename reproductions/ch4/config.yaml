# Chapter 4: RL-IK (PPO-IK, TD3-IK) against joint-level control on the Panda pick-and-place task
# over a wall (Figure 2.1), and the "suicidal" naive reward of Section 2.1.4.2.
#
# The thesis gives no hyperparameters, step budgets or reward weights for chapter 4 (they are in its
# reference [93], a master's thesis that is not available here); every value below names its source.
#
# Why one experiment per (algorithm, control mode): Figures 4.3 and 4.4 compare the variants at equal
# wall-clock time, but a profile's budget is in env steps and one step of RL-IK (a whole planned move,
# ~1000 physics steps) costs ~100x a joint-control step (12 physics steps). Separate experiments let
# each variant get the number of steps that fills the same wall-clock time.
chapter: ch4
title: "RL-IK: reinforcement learning with inverse kinematics on the Panda pick-and-place task (thesis chapter 4)"

envs:
  # Joint-position control, shaped reward of Section 4.4. The env's ShapedReward charges move_cost per
  # action; with 400 actions per episode here against 8 in RL-IK the default 0.1 would cost 40 per
  # episode, more than any crash (5 at most), and would itself teach "suicide". 0.002 = 0.1 * 8 / 400
  # makes the time cost per episode the same as in RL-IK; every other term telescopes (progress) or is
  # per episode (bonuses, collision), so the two envs' returns are on the same scale.
  PandaPickPlaceWall-shaped-v0:
    label: joint control, shaped reward
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallEnv"
    kwargs: {reward: shaped, shaped: {move_cost: 0.002}}
  # Joint control on the fixed start with the transport term measured over the wall (the IK env of that reading
  # is below): the joint-control side of the claim profile (medium) and of its searches
  PandaPickPlaceWall-shaped-fixed-overwall-v0:
    label: joint control, shaped reward, fixed start, transport measured over the wall
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallEnv"
    kwargs: {reward: shaped, start_region: 0.0, shaped: {move_cost: 0.002, transport_path: over_wall}}
  # RL-IK (Algorithm 4.1): one action = one TCP target pose reached by the LM iterates, <= 8 moves.
  PandaPickPlaceWallIK-shaped-v0:
    label: RL-IK, shaped reward
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped}
  # The second reading of the task's start (the thesis does not say whether the object's start varies
  # between episodes; Fig 2.1 shows one scene): the cube starts at the centre of its region every
  # episode (x 0.5, y -0.225, yaw 0), so a fixed sequence of eight moves solves it. The envs above draw
  # the start from the whole region (x 0.40-0.60, y -0.30 to -0.15, yaw +-45 degrees) at every reset.
  PandaPickPlaceWallIK-shaped-fixed-v0:
    label: RL-IK, shaped reward, fixed start
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped, start_region: 0.0}
  # The fixed start with every bit of the episode's progress (approach, alignment, transport) taken back
  # when a move ends in a collision or a time-out (ShapedReward.violation_forfeit = 1: potential-based
  # shaping with a zero potential at a crash). Why: on the fixed start the long run of search setting t25
  # (collision_early 1.11 against an approach paid 4.9 per metre) learnt to crash into the table beside
  # the cube in its first move, which paid +1.2 (approach +2.6, collision -1.1), Section 4.4's "suicide".
  PandaPickPlaceWallIK-shaped-fixed-forfeit-v0:
    label: RL-IK, shaped reward, fixed start, progress forfeited on a crash
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped, start_region: 0.0, shaped: {violation_forfeit: 1.0}}
  # The fixed start with the transport term read along the shortest path over the wall's crest
  # (ShapedReward.transport_path = over_wall) instead of the straight line to the tray, which runs through
  # the wall: with the straight line, lifting the cube over the wall makes its distance to the tray grow
  # (the scripted solution's lift costs 0.29 at the default weight), and carrying it low towards the wall
  # pays until it hits the wall. Why: the long run of t25 on the fixed start learnt to grip and lift the
  # cube but never carried it over.
  PandaPickPlaceWallIK-shaped-fixed-overwall-v0:
    label: RL-IK, shaped reward, fixed start, transport measured over the wall
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped, start_region: 0.0, shaped: {transport_path: over_wall}}
  # Both fixes together: the fixed start, the transport over the wall and the progress forfeited on a crash
  # (the long runs of t25 on the fixed start learnt to crash beside the cube whatever the transport term).
  PandaPickPlaceWallIK-shaped-fixed-overwall-forfeit-v0:
    label: RL-IK, shaped reward, fixed start, transport measured over the wall, progress forfeited on a crash
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped, start_region: 0.0, shaped: {transport_path: over_wall, violation_forfeit: 1.0}}
  # Issue 37's root-cause experiments ("Why no agent learns the task" in the report). Every env below sets the
  # new options explicitly; their defaults (observation: euler, reward as named, grasped_start: 0) are the
  # behaviour of every env above. The claim arms' env (fixed start, transport over the wall) with:
  # H1, the observation without a branch cut (envs/panda/observation.py: rotations as two columns, TCP->cube
  # and cube->tray vectors, a grasp flag), for both envs so that a comparison of the two stays fair;
  PandaPickPlaceWallIK-shaped-fixed-overwall-relative-v0:
    label: RL-IK, shaped reward, fixed start, transport measured over the wall, relative observation
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped, start_region: 0.0, observation: relative, shaped: {transport_path: over_wall}}
  PandaPickPlaceWall-shaped-fixed-overwall-relative-v0:
    label: joint control, shaped reward, fixed start, transport measured over the wall, relative observation
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallEnv"
    kwargs: {reward: shaped, start_region: 0.0, observation: relative, shaped: {move_cost: 0.002, transport_path: over_wall}}
  # H3, the staged reward (envs/panda/reward.py: StagedReward, its default weights) in place of the shaped one
  # (an algorithm's shaped-reward weights merged into these kwargs are not read under reward: staged);
  PandaPickPlaceWallIK-staged-fixed-v0:
    label: RL-IK, staged reward, fixed start
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: staged, start_region: 0.0}
  # H1 and H3 together (the candidate default of the claim arms' rerun), for both envs; the joint env's move
  # cost scaled by 8/400 as its shaped reward's (the staged terms telescope: per episode, not per step)
  PandaPickPlaceWallIK-staged-v0:
    label: RL-IK, staged reward
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: staged}
  PandaPickPlaceWallIK-staged-fixed-relative-v0:
    label: RL-IK, staged reward, fixed start, relative observation
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: staged, start_region: 0.0, observation: relative}
  PandaPickPlaceWall-staged-fixed-relative-v0:
    label: joint control, staged reward, fixed start, relative observation
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallEnv"
    kwargs: {reward: staged, start_region: 0.0, observation: relative, staged: {move_cost: 0.002}}
  # H9's fix (the claim arms on the root-cause reading): a grip needs the cube between the fingers, not closed
  # fingers pressed onto its top (envs.panda.queries.GRIP_CHECKS)
  PandaPickPlaceWallIK-staged-fixed-relative-between-v0:
    label: RL-IK, staged reward, fixed start, relative observation, grip between the fingers
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: staged, start_region: 0.0, observation: relative, grip_check: between}
  # H10's fix: a placed stage (envs.panda.reward.StagedReward.place) between the carry stage (7) and success
  # (10): the gripper open with the cube inside the tray, a finger still touching it or the cube still moving
  PandaPickPlaceWallIK-staged-fixed-relative-between-place-v0:
    label: RL-IK, staged reward with a placed stage, fixed start, relative observation, grip between the fingers
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: staged, start_region: 0.0, observation: relative, grip_check: between, staged: {place: 8.5}}
  PandaPickPlaceWall-staged-fixed-relative-between-place-v0:
    label: joint control, staged reward with a placed stage, fixed start, relative observation, grip between the fingers
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallEnv"
    kwargs: {reward: staged, start_region: 0.0, observation: relative, staged: {move_cost: 0.002, place: 8.5}, grip_check: between}
  # H4, a separate reading and a departure from the thesis (never a default): half of the training resets
  # start from the scripted grasp (cube held and lifted after three moves); the experiment's eval_env_kwargs
  # set grasped_start back to 0, so every evaluation starts where the task starts.
  PandaPickPlaceWallIK-shaped-fixed-overwall-grasped-v0:
    label: RL-IK, shaped reward, fixed start, transport measured over the wall, half the training resets from a grasp (H4 reading)
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: shaped, start_region: 0.0, shaped: {transport_path: over_wall}, grasped_start: 0.5}
  # RL-IK with the naive reward of Section 2.1.4.2: r = col - d + I_goal - n (1 - I_goal), c = 10.
  PandaPickPlaceWallIK-naive-v0:
    label: RL-IK, naive reward
    entry_point: "envs.panda.pick_place:PandaPickPlaceWallIKEnv"
    kwargs: {reward: naive, collision_penalty: 10.0}

algorithms:
  ppo:
    algo: ppo
    label: PPO
    source: >-
      Not in the thesis. Schulman et al. (2017) MuJoCo settings, which are SB3's PPO defaults (as in ch3):
      2048 steps per rollout, minibatch 64, 10 epochs, lr 3e-4, GAE 0.95, clip 0.2, (64, 64) tanh networks.
      RL-IK episodes have at most 8 steps, so 2048 steps would be 256 episodes or more and ~5 minutes of
      simulation per update (2.5 updates in the quick budget): on the IK env a rollout is 128 steps (16 to 128
      episodes) in minibatches of 32, our choice.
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
    env_hyperparams:
      PandaPickPlaceWallIK-shaped-v0: {n_steps: 128, batch_size: 32}
      PandaPickPlaceWallIK-naive-v0: {n_steps: 128, batch_size: 32}
  td3:
    algo: td3
    label: TD3
    source: >-
      Not in the thesis (which suspects its own TD3 settings were wrong for the task, 4.5). Fujimoto et al.
      (2018) as in rl-baselines3-zoo's MuJoCo TD3 entries (as in ch3): lr 1e-3, batch 100, net (400, 300),
      Gaussian exploration noise 0.1, one gradient step per env step; 10000 uniform random start steps on the
      joint env (25 episodes), 250 on the IK env (30 to 250 episodes; 10000 would exceed the quick budget of 7000).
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
    env_hyperparams:
      PandaPickPlaceWallIK-shaped-v0: {learning_starts: 250}
      PandaPickPlaceWallIK-shaped-fixed-v0: {learning_starts: 250}
      PandaPickPlaceWallIK-shaped-fixed-overwall-v0: {learning_starts: 250}
      PandaPickPlaceWallIK-naive-v0: {learning_starts: 250}
  # Not a learner: the scripted 8-move solution with Gaussian noise on every action (a harness task)
  scripted_noise:
    entry: reproductions.ch4.task:noise_sweep
    label: scripted solution with action noise
    source: >-
      Not in the thesis: envs.panda.check_scripted's policy (the solution the IK action space allows) with
      noise of std S on every move, for how far an exploring policy may wander from the solution and still
      solve the task. The levels span the searches' exploration: PPO-IK's initial std exp(log_std_init) in
      0.05-0.37, TD3-IK's action noise in 0.02-0.30.
    params: {noise: [0.0, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.3, 0.4], episodes: 50}
  # Not learners either (issue 37): the scripted solution's noise put on one group of action dimensions at a
  # time (H2), and the returns of hand-written policies that stop at, or crash at, each stage of the task (H3)
  scripted_noise_dims:
    entry: reproductions.ch4.task:noise_dims_sweep
    label: scripted solution with action noise on one group of dimensions
    source: >-
      Not in the thesis: envs.panda.check_scripted's policy with Gaussian noise of std S on the position, the
      orientation or the gripper entries of every move only (the others exact), for which dimensions the
      solution's basin is narrow in; the levels span PPO-IK's initial std (0.05-0.37 in the searches).
    params: {noise: [0.05, 0.1, 0.15, 0.25, 0.35], episodes: 30, groups: [position, orientation, gripper, all]}
  handwritten:
    entry: reproductions.ch4.reward_order:reward_order
    label: hand-written policies that stop or crash at each stage
    source: >-
      Not in the thesis: envs.panda.handwritten's policies (the scripted solution cut short, held, or ending
      in a crash at each stage), their returns under an env's reward; on a shaped-reward env with
      ppo_ik_t25's weights (the claim arms' reward).
    params: {starts: [0], shaped_of: ppo_ik_t25}
  # Not learners (issue 37's H6): the noisy return along the straight path in action space from the zero
  # action (an untrained policy's mean) to the scripted solution, with a learner's initial exploration noise:
  # the staged-reward arms' (std 0.05 on position, 0.37 on orientation and gripper: exp(-3), exp(-1)) and
  # ppo_ik_t25's (0.36 on every dimension: exp(-1.02))
  blend_perdim:
    entry: reproductions.ch4.landscape:blend_sweep
    label: zero action to scripted solution, per-dimension noise
    source: >-
      Not in the thesis: envs.panda.check_scripted's policy scaled by a blend in [0, 1] towards the zero action,
      with Gaussian noise of the staged-reward arms' initial std (0.05 on position, 0.37 on orientation and
      gripper), the returns under an env's reward; on a shaped-reward env with ppo_ik_t25's weights.
    params: {blend: [0.0, 0.25, 0.5, 0.75, 1.0], episodes: 30, noise: [0.05, 0.05, 0.05, 0.37, 0.37, 0.37, 0.37], shaped_of: ppo_ik_t25}
  blend_t25:
    entry: reproductions.ch4.landscape:blend_sweep
    label: zero action to scripted solution, ppo_ik_t25's noise
    source: >-
      Not in the thesis: as blend_perdim, with ppo_ik_t25's initial std (0.36 on every dimension).
    params: {blend: [0.0, 0.25, 0.5, 0.75, 1.0], episodes: 30, noise: 0.36, shaped_of: ppo_ik_t25}
  blend_quiet:
    entry: reproductions.ch4.landscape:blend_sweep
    label: zero action to scripted solution, quiet noise
    source: >-
      Not in the thesis: as blend_perdim, with H6's fix candidate: std 0.05 on position, roll and pitch, 0.135
      on yaw and 0.37 on the gripper (exp(-3), exp(-2), exp(-1)).
    params: {blend: [0.0, 0.25, 0.5, 0.75, 1.0], episodes: 30, noise: [0.05, 0.05, 0.05, 0.05, 0.05, 0.135, 0.37], shaped_of: ppo_ik_t25}
  # Not a learner (issue 37's H9): the gripper closed above the cube before the descent, or open, down to heights
  # above the scripted grasp, then a 5 cm lift with the quiet exploration noise on the lifting move
  descent_quiet:
    entry: reproductions.ch4.grasp_tilt:descent_sweep
    label: closed or open descent onto the cube, then a lift under quiet noise
    source: >-
      Not in the thesis: the scripted solution's first two moves (envs.panda.scripted) with the gripper closed
      above the cube or open, the grasp at a height above the scripted one, then raised by 5 cm with Gaussian
      noise of the quiet std on the lifting move.
    params: {dz_cm: [0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0], closed: [true, false], episodes: 20, lift: 0.05,
             noise: [0.05, 0.05, 0.05, 0.05, 0.05, 0.135, 0.37]}
  # Not a learner (issue 37's H8): the scripted grasp closed with its roll or pitch tilted off top-down, then
  # a 5 cm lift with the quiet exploration noise on the lifting move
  release_quiet:
    entry: reproductions.ch4.release:release_sweep
    label: scripted carry, then a release in the tray under quiet noise
    source: >-
      Not in the thesis: the scripted solution's first five moves (envs.panda.scripted), then the release move to
      the scripted release position raised by dz with the gripper's pitch tilted by a signed angle and the gripper
      opened, with Gaussian noise of the quiet std on that move, then a move straight up with the gripper open.
    params: {pitch: [0.0, 5.0, 10.0, 15.0], dz_cm: [0.0, 3.0, 8.0], episodes: 20,
             noise: [0.05, 0.05, 0.05, 0.05, 0.05, 0.135, 0.37]}
  tilt_quiet:
    entry: reproductions.ch4.grasp_tilt:tilt_sweep
    label: tilted grasp, then a lift under quiet noise
    source: >-
      Not in the thesis: the scripted solution's grasp (envs.panda.scripted) closed with its roll or pitch tilted
      by a signed angle, then raised by 5 cm with Gaussian noise of the quiet std (0.05 on position, roll and pitch,
      0.135 on yaw, 0.37 on the gripper) on the lifting move.
    params: {tilt: [-15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0], axes: [roll, pitch], episodes: 20, lift: 0.05,
             noise: [0.05, 0.05, 0.05, 0.05, 0.05, 0.135, 0.37]}

# ---------------------------------------------------------------------------------------------------
# Searches for settings that learn (issue 13), on seed 100 (never a reported seed): random search
# (harness/search.py), 30 trials each. What the quick records show: PPO-IK's policy std stays at
# 0.9-1.0 of the action range (targets all over the workspace), ~600 episodes a run, no grasp ever,
# so exploration scale, rollout length, discount and the shaped reward's weights are what is searched,
# and SB3's VecNormalize (observations: joint angles and velocities, poses and a move counter on very
# different scales; PPO also its rewards), as rl-baselines3-zoo normalizes many of its PPO entries.
# The thesis's reward structure (Section 4.4) stays: only its weights move, including the two terms of
# its list that the first reading left out (envs/panda/reward.py): a bonus for gripping the cube before
# any lift (grip_bonus) and progress of the gripper's alignment with a grasp (align_gain), 0 by default.
# How narrow the task is (python -m envs.panda.check_scripted --episodes 100 --reward shaped --noise S):
# the scripted policy with Gaussian noise of S (action units) on every move succeeds in 99 % of 100
# episodes at S = 0.02, 50 % at 0.05, 15 % at 0.1, 0 % at 0.2 (cube lifted in 3 %) and 0.4, so PPO-IK's initial log std is
# drawn from [-3, -1] (std 0.05-0.37) rather than around 1: a first search with [-2, 0] (5 trials,
# superseded) had its widest trial end every evaluation episode with a crash in the first move.
searches:
  ppo_ik:
    base: ppo
    trials: 30
    sampler_seed: 0
    description: PPO-IK, shaped reward
    space:
      hyperparams.learning_rate: {log_uniform: [3.0e-5, 1.0e-3]}
      hyperparams.n_steps: {choice: [64, 128, 256, 512]}
      hyperparams.batch_size: {choice: [32, 64]}
      hyperparams.n_epochs: {choice: [5, 10, 20]}
      hyperparams.gamma: {choice: [0.9, 0.95, 0.99]}
      hyperparams.gae_lambda: {choice: [0.8, 0.9, 0.95, 1.0]}
      hyperparams.ent_coef: {log_uniform: [1.0e-5, 1.0e-2]}
      hyperparams.clip_range: {choice: [0.1, 0.2, 0.3]}
      hyperparams.policy_kwargs.log_std_init: {uniform: [-3.0, -1.0]}
      hyperparams.policy_kwargs.net_arch: {choice: [{pi: [64, 64], vf: [64, 64]}, {pi: [256, 256], vf: [256, 256]}]}
      env_kwargs.shaped.approach_gain: {uniform: [1.0, 8.0]}
      env_kwargs.shaped.grasp_bonus: {uniform: [1.0, 10.0]}
      env_kwargs.shaped.transport_gain: {uniform: [2.0, 8.0]}
      env_kwargs.shaped.collision_early: {uniform: [1.0, 10.0]}
      env_kwargs.shaped.grip_bonus: {uniform: [0.0, 5.0]}
      env_kwargs.shaped.align_gain: {uniform: [0.0, 2.0]}
      normalize.norm_obs: {choice: [true, false]}
      normalize.norm_reward: {choice: [true, false]}
  # The same effort for TD3-IK and for the joint-control baselines: 30 trials each, of about the mean wall
  # time of a PPO-IK trial (5.0 min), on the reading where PPO-IK got furthest (the fixed start: ppo_ik_t25
  # grips and lifts the cube there) with the transport term measured over the wall, and under ppo_ik_t25's
  # reward weights (env_kwargs_of), so that a search's returns compare trial with trial and the claim
  # profile's variants share one reward. They search hyperparameters and observation normalisation only.
  # Why over the wall: the first five TD3-IK trials ran with the straight-line transport (search_td3_ik);
  # td3_ik_t01 grips and lifts the cube in its first move in every evaluation from 3750 moves on, then
  # carries it straight at the tray, 1 cm above the table, into the wall (transport +0.42, collision -1.09).
  # TD3 joint first: its space is the one TD3-IK starts from
  td3_joint:
    base: td3
    trials: 30
    sampler_seed: 2
    env_kwargs_of: ppo_ik_t25
    description: TD3, joint control, fixed start, transport over the wall, ppo_ik_t25's reward weights
    space: &td3_space
      hyperparams.learning_rate: {log_uniform: [1.0e-4, 3.0e-3]}
      hyperparams.batch_size: {choice: [64, 100, 256]}
      hyperparams.gamma: {choice: [0.9, 0.95, 0.99]}
      hyperparams.tau: {choice: [0.005, 0.02]}
      hyperparams.action_noise.sigma: {uniform: [0.05, 0.5]}
      hyperparams.policy_kwargs.net_arch: {choice: [[64, 64], [256, 256], [400, 300]]}
      normalize.norm_obs: {choice: [true, false]}
  td3_ik:
    base: td3
    trials: 30
    sampler_seed: 1
    env_kwargs_of: ppo_ik_t25
    description: TD3-IK, ppo_ik_t25's reward weights
    # Exploration noise from [0.02, 0.3] on the IK env (the noise check above: with 0.2 the scripted
    # policy lifts the cube in 3 % of episodes, so wider noise would fill the buffer with no grasp at all)
    space:
      <<: *td3_space
      hyperparams.action_noise.sigma: {uniform: [0.02, 0.3]}
  ppo_joint:
    base: ppo
    trials: 30
    sampler_seed: 3
    env_kwargs_of: ppo_ik_t25
    description: PPO, joint control, fixed start, transport over the wall, ppo_ik_t25's reward weights
    space:
      hyperparams.learning_rate: {log_uniform: [3.0e-5, 1.0e-3]}
      hyperparams.n_steps: {choice: [512, 1024, 2048, 4096]}
      hyperparams.batch_size: {choice: [64, 128, 256]}
      hyperparams.n_epochs: {choice: [5, 10, 20]}
      hyperparams.gamma: {choice: [0.95, 0.99, 0.995]}
      hyperparams.gae_lambda: {choice: [0.8, 0.9, 0.95, 1.0]}
      hyperparams.ent_coef: {log_uniform: [1.0e-5, 1.0e-2]}
      hyperparams.clip_range: {choice: [0.1, 0.2, 0.3]}
      hyperparams.policy_kwargs.log_std_init: {uniform: [-2.0, 0.0]}
      hyperparams.policy_kwargs.net_arch: {choice: [{pi: [64, 64], vf: [64, 64]}, {pi: [256, 256], vf: [256, 256]}]}
      normalize.norm_obs: {choice: [true, false]}
      normalize.norm_reward: {choice: [true, false]}

# ---------------------------------------------------------------------------------------------------
# Budgets.
#
# Throughput measured here (2-core x86_64 shared with other work, load average about 3 while measuring;
# torch 2.13 CPU, one thread per job, two jobs at once as in a 2-worker sweep; learn() only, no
# evaluation; 60 s each), with the quick profile's hyperparameters:
#     python -m reproductions.ch4.throughput measure <experiment> --seconds 60 [--set '{"learning_starts": 2000}']
#   PPO,   joint env:  309 env steps/s
#   TD3,   joint env:  590 steps/s before learning_starts (uniform random actions), 42 steps/s after
#   PPO-IK (IK env):   7.2 steps/s (initial policy: wide Gaussian, targets all over the workspace)
#   TD3-IK (IK env):   8.4 steps/s before learning_starts, 11.5 steps/s after
# An IK move simulates up to 8 s (1920 physics steps of 1/240 s; a move to where the arm already is costs
# almost nothing), a joint step 12 physics steps, so the IK rates depend on the policy: a policy that
# keeps asking for unreachable targets can halve them. Under heavier load (load average 4-5 on the two
# cores) every rate here was 2-4x lower.
# Evaluation comes on top: ~5.4 s per 5-episode evaluation on the joint env (2000 deterministic steps),
# 1-10 s on the IK env (40 moves at most).
#
# quick: every job ~12-13 min of wall-clock time (training + 10 evaluations) at the rates above, 3 seeds,
#   5 experiments: 15 jobs, ~190 CPU-min, ~1.6 h on 2 workers at those rates; ~2 h or more when the
#   machine is busier or the IK policies slower. Steps per job = measured steps/s x ~750 s of training:
#   PPO joint 200k, TD3 joint 40k (10k random + 30k at 42/s), PPO-IK 5120 (40 rollouts of 128),
#   TD3-IK 7000 (250 random), PPO-IK naive 5120 (same budget as PPO-IK shaped, which it is compared with).
#   The verdicts compare the variants at the shortest run's wall-clock time (the common horizon), so a
#   rate that differs from the estimate shortens the comparison rather than biasing it.
#   python -m harness run ch4 --profile quick
#   python -m reproductions.ch4.throughput estimate --profile quick   (the estimate from the rates below;
#   `python -m harness run ch4 --profile quick --dry-run` reads the same rates: 1.7 h on 2 workers)
#   Measured: the committed quick run (results/quick/ch4) took 66 min on 2 workers, 2.1 CPU-hours, jobs
#   of 5-11 min (TD3-IK fastest, PPO-IK with the naive reward slowest): faster than the rates above
#   predict (for its first 12 minutes one chapter 3 job ran beside it).
# full: 10x the quick steps (~2 h per job at the rates above), 5 seeds as in the thesis ("five runs"),
#   25 jobs ~ 55 CPU-hours: a cluster (--executor ray) or a long run on a workstation.
# smoke: one seed, a few steps, for CI: the whole chapter in under a minute.
#
# estimated_steps_per_s is the measured rate including evaluation time (steps / (train + eval time)).
# Info keys summarised at the end of every evaluation episode (see envs/panda/pick_place.py): termination
# causes and colliding objects become fractions, the rest is averaged over the evaluation's episodes.
notes:
  episode_info: &episode_info
    - termination
    - is_success
    - collision_with
    - cube_lifted
    - joint_path_length
    - joint_mean_sq_jerk
    - joint_log_dimensionless_jerk
    - joint_mean_sq_jerk_20hz
    - joint_log_dimensionless_jerk_20hz
  smoke_joint: &smoke_joint
    seeds: 1
    total_timesteps: 256
    eval_freq: 128
    n_eval_episodes: 1
    checkpoint_freq: 128
    max_episode_steps: 64
    episode_info: *episode_info
  smoke_ik: &smoke_ik
    seeds: 1
    total_timesteps: 16
    eval_freq: 8
    n_eval_episodes: 1
    checkpoint_freq: 8
    episode_info: *episode_info
  quick: &quick
    seeds: 3
    n_eval_episodes: 5
    episode_info: *episode_info
  full: &full
    seeds: 5
    n_eval_episodes: 10
    episode_info: *episode_info

experiments:
  ppo_joint:
    kind: rl
    description: PPO with joint-position control, shaped reward (Fig 4.3, smoothness)
    algorithms: [ppo, ppo_joint_t27]  # ppo in smoke, quick and full; the search's ppo_joint_t27 in medium
    envs: [PandaPickPlaceWall-shaped-v0, PandaPickPlaceWall-shaped-fixed-overwall-v0]  # the second in medium only
    thesis_ids: ["Fig 4.3", "Smoothness"]
    profiles:
      smoke: {<<: *smoke_joint, algorithms: [ppo], envs: [PandaPickPlaceWall-shaped-v0], hyperparams: {ppo: {n_steps: 128, batch_size: 64, n_epochs: 2}}}
      quick: {<<: *quick, algorithms: [ppo], envs: [PandaPickPlaceWall-shaped-v0], total_timesteps: 200000, eval_freq: 20000, checkpoint_freq: 50000, estimated_steps_per_s: {ppo: 270}}
      # The claim profile's PPO arm (issue 13): the matched search's best trial by its ranking (last-window
      # success, then cube lifted, then return; search.py), ppo_joint_t27 (lifts the cube in its last three
      # evaluations, return 11.9; ppo_ik_t25's reward weights, as the PPO-IK arm), on the PPO-IK arm's task
      # (fixed start, transport over the wall), 5 seeds, evaluation over 10 episodes 16 times a run as there.
      # Steps for at least the PPO-IK arm's wall-clock time, so that the common horizon T is not cut short by
      # this arm: its seed 0 ran at 12.4 moves/s here for its first 9000 moves (65 min for 49152); t27 ran
      # 100352 steps in 6.2 min (270 steps/s, evaluation included, beside one other job), so 1044480 steps
      # (2040 rollouts of 512, ~64 min).
      medium: {<<: *quick, seeds: 5, n_eval_episodes: 10, algorithms: [ppo_joint_t27], envs: [PandaPickPlaceWall-shaped-fixed-overwall-v0],
               total_timesteps: 1044480, eval_freq: 65280, checkpoint_freq: 130560, estimated_steps_per_s: {ppo_joint_t27: 270}}
      full: {<<: *full, algorithms: [ppo], envs: [PandaPickPlaceWall-shaped-v0], total_timesteps: 2000000, eval_freq: 100000, checkpoint_freq: 200000, estimated_steps_per_s: {ppo: 280}}
  ppo_ik:
    kind: rl
    description: PPO-IK (RL-IK), shaped reward (Fig 4.3, smoothness, shaped side of the terminations)
    algorithms: [ppo, ppo_ik_t25]  # ppo in smoke, quick and full; the search's ppo_ik_t25 in medium
    envs: [PandaPickPlaceWallIK-shaped-v0, PandaPickPlaceWallIK-shaped-fixed-overwall-v0]  # the second in medium only
    thesis_ids: ["Fig 4.3", "Smoothness", "Terminations"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [ppo], envs: [PandaPickPlaceWallIK-shaped-v0], hyperparams: {ppo: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      quick: {<<: *quick, algorithms: [ppo], envs: [PandaPickPlaceWallIK-shaped-v0], total_timesteps: 5120, eval_freq: 512, checkpoint_freq: 1024, estimated_steps_per_s: {ppo: 6.5}}
      # The claim profile (issue 13): the search's best setting (ppo_ik_t25, the only one that lifts the cube) on
      # the reading where it got furthest (the fixed start), with the transport term measured over the wall
      # (the reading of the other variants' searches, see there), 5 seeds as in the thesis, 49152 moves (its
      # stage-2 run on the fixed start took 45 min on one core beside another job; its seed 0 here ran at 12.4
      # moves/s for its first 9000 moves, 65 min for the run)
      medium: {<<: *quick, seeds: 5, n_eval_episodes: 10, algorithms: [ppo_ik_t25], envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0],
               total_timesteps: 49152, eval_freq: 3072, checkpoint_freq: 6144, estimated_steps_per_s: {ppo_ik_t25: 13}}
      full: {<<: *full, algorithms: [ppo], envs: [PandaPickPlaceWallIK-shaped-v0], total_timesteps: 51200, eval_freq: 2560, checkpoint_freq: 5120, estimated_steps_per_s: {ppo: 7}}
  td3_joint:
    kind: rl
    description: TD3 with joint-position control, shaped reward (Fig 4.4, smoothness)
    algorithms: [td3, td3_joint_t17]  # td3 in smoke, quick and full; the search's td3_joint_t17 in medium
    envs: [PandaPickPlaceWall-shaped-v0, PandaPickPlaceWall-shaped-fixed-overwall-v0]  # the second in medium only
    thesis_ids: ["Fig 4.4", "Smoothness"]
    profiles:
      smoke: {<<: *smoke_joint, algorithms: [td3], envs: [PandaPickPlaceWall-shaped-v0], hyperparams: {td3: {learning_starts: 128, batch_size: 32}}}
      quick: {<<: *quick, algorithms: [td3], envs: [PandaPickPlaceWall-shaped-v0], total_timesteps: 40000, eval_freq: 4000, checkpoint_freq: 20000, estimated_steps_per_s: {td3: 50}}
      # The claim profile's TD3 arm (issue 13), by the PPO arm's rule: the matched search's best trial by its
      # ranking (search.py), td3_joint_t17 (lifts the cube in two of its last three evaluations, return 7.3;
      # no trial succeeds), under ppo_ik_t25's reward weights on the PPO-IK arm's task, 3 seeds, evaluation
      # over 10 episodes 16 times a run. Steps for about the PPO arms' hour: t17 (400-300 networks, batch 256)
      # ran its 17500 learning steps after the 10000 random ones at 36 steps/s (evaluation included, beside
      # one other job), so 140000 steps (~65 min).
      medium: {<<: *quick, seeds: 3, n_eval_episodes: 10, algorithms: [td3_joint_t17], envs: [PandaPickPlaceWall-shaped-fixed-overwall-v0],
               total_timesteps: 140000, eval_freq: 8750, checkpoint_freq: 35000, estimated_steps_per_s: {td3_joint_t17: 36}}
      full: {<<: *full, algorithms: [td3], envs: [PandaPickPlaceWall-shaped-v0], total_timesteps: 400000, eval_freq: 20000, checkpoint_freq: 50000, estimated_steps_per_s: {td3: 42}}
  td3_ik:
    kind: rl
    description: TD3-IK (RL-IK), shaped reward (Fig 4.4, smoothness)
    algorithms: [td3, td3_ik_t01]  # td3 in smoke, quick and full; the search's td3_ik_t01 in medium
    envs: [PandaPickPlaceWallIK-shaped-v0, PandaPickPlaceWallIK-shaped-fixed-overwall-v0]  # the second in medium only
    thesis_ids: ["Fig 4.4", "Smoothness"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [td3], envs: [PandaPickPlaceWallIK-shaped-v0], hyperparams: {td3: {learning_starts: 8, batch_size: 8}}}
      quick: {<<: *quick, algorithms: [td3], envs: [PandaPickPlaceWallIK-shaped-v0], total_timesteps: 7000, eval_freq: 700, checkpoint_freq: 1400, estimated_steps_per_s: {td3: 10}}
      # The claim profile's TD3-IK arm (issue 13), by the PPO arm's rule: the matched search's best trial by its
      # ranking (search.py; over search_td3_ik_overwall's 30 trials, the arm's task), td3_ik_t01 (lifts the
      # cube in each of its last three evaluations, return 9.8, then crashes into the wall; no trial
      # succeeds), under ppo_ik_t25's reward weights on the PPO-IK arm's task, 3 seeds, evaluation over 10
      # episodes 16 times a run. Moves for about the other arms' hour: t01 (400-300 networks, batch 64) ran
      # its last 1500 moves at 8.5 moves/s (evaluation included, beside one other job), so 32000 moves (~63 min).
      medium: {<<: *quick, seeds: 3, n_eval_episodes: 10, algorithms: [td3_ik_t01], envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0],
               total_timesteps: 32000, eval_freq: 2000, checkpoint_freq: 4000, estimated_steps_per_s: {td3_ik_t01: 8.5}}
      full: {<<: *full, algorithms: [td3], envs: [PandaPickPlaceWallIK-shaped-v0], total_timesteps: 70000, eval_freq: 3500, checkpoint_freq: 7000, estimated_steps_per_s: {td3: 11}}
  reward_naive:
    kind: rl
    description: PPO-IK with the naive reward of Section 2.1.4.2 (terminations; the shaped side is ppo_ik)
    algorithms: [ppo]
    envs: [PandaPickPlaceWallIK-naive-v0]
    thesis_ids: ["Terminations"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      quick: {<<: *quick, total_timesteps: 5120, eval_freq: 512, checkpoint_freq: 1024, estimated_steps_per_s: {ppo: 6.5}}
      full: {<<: *full, total_timesteps: 51200, eval_freq: 2560, checkpoint_freq: 5120, estimated_steps_per_s: {ppo: 7}}
  narrowness:
    kind: task
    description: "How narrow the task is: the scripted solution's success and lift rates under Gaussian action noise, fixed and random start"
    algorithms: [scripted_noise]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0, PandaPickPlaceWallIK-shaped-v0]
    thesis_ids: ["Fig 4.3", "Fig 4.4"]
    profiles:
      smoke: {seeds: 1, params: {scripted_noise: {noise: [0.0, 0.2], episodes: 2}}, estimated_seconds: 3}
      quick: {seeds: 1, estimated_seconds: 200}
      medium: {seeds: 1, estimated_seconds: 200}
      full: {seeds: 1, params: {scripted_noise: {episodes: 200}}, estimated_seconds: 800}
  search_ppo_ik:
    kind: rl
    description: "Issue 13's search: 30 random PPO-IK settings (hyperparameters and the shaped reward's weights) on seed 100, 6144 moves each"
    algorithms: [ppo_ik]
    envs: [PandaPickPlaceWallIK-shaped-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [ppo_ik_t00, ppo_ik_t01], seeds: [100], hyperparams: {ppo_ik: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      # planned at ~15 min a trial (7 moves/s); the first five trials (of a superseded space) took 2.5-11 min,
      # 18 moves/s on average (evaluation included): 30 trials ~3 CPU-hours
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 6144, eval_freq: 768, checkpoint_freq: 1536, estimated_steps_per_s: {ppo_ik: 18}}
  # The fixed-start reading of the task (envs above): a cube that starts anywhere in its region asks the
  # policy to place the gripper within ~1 cm of a position it reads from the observation (the noise
  # check: 0.05 action units, 1.5 cm, halves the scripted policy's success), which none of the 30 trials
  # learnt in 6144 moves; with a fixed start the task is an open-loop sequence of eight poses. A probe
  # first: the search's three best settings on the fixed start (t25 grips and lifts the cube in its
  # first two moves at 2304 moves, and loses it again).
  search_ppo_ik_fixed:
    kind: rl
    description: "Probe: the PPO-IK search's three best settings on the fixed-start task (the cube starts at the centre of its region), 6144 moves each"
    algorithms: [ppo_ik_t25, ppo_ik_t12, ppo_ik_t13]
    envs: [PandaPickPlaceWallIK-shaped-fixed-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [ppo_ik_t25], seeds: [100], hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 6144, eval_freq: 768, checkpoint_freq: 1536, estimated_steps_per_s: {ppo_ik_t25: 18, ppo_ik_t12: 18, ppo_ik_t13: 18}}
  # The same 30 settings (same drawn values) on the fixed start with the progress forfeited on a crash
  # (envs above), where no setting's weights can make a crash pay.
  search_ppo_ik_forfeit:
    kind: rl
    description: "The PPO-IK search's 30 settings on the fixed-start task with the episode's progress forfeited on a crash, 6144 moves each"
    algorithms: [ppo_ik]
    envs: [PandaPickPlaceWallIK-shaped-fixed-forfeit-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [ppo_ik_t00], seeds: [100], hyperparams: {ppo_ik: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 6144, eval_freq: 768, checkpoint_freq: 1536, estimated_steps_per_s: {ppo_ik: 18}}
  # Stage 2: 6144 moves are 12 to 96 PPO updates, a screening budget. The three best settings of the
  # PPO-IK search by its ranking (t25, the only one to lift the cube, then t12 and t13 by return) rerun
  # with 8x the moves, on both readings of the start (fixed start first: its moves are faster). Seed 100.
  search_ppo_ik_long:
    kind: rl
    description: "Stage 2 of the PPO-IK search: its three best settings (t25, t12, t13) with 49152 moves each, fixed and random start"
    algorithms: [ppo_ik_t25, ppo_ik_t12, ppo_ik_t13]
    envs: [PandaPickPlaceWallIK-shaped-fixed-v0, PandaPickPlaceWallIK-shaped-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [ppo_ik_t25], envs: [PandaPickPlaceWallIK-shaped-fixed-v0], seeds: [100], hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 49152, eval_freq: 3072, checkpoint_freq: 6144, estimated_steps_per_s: {ppo_ik_t25: 18, ppo_ik_t12: 18, ppo_ik_t13: 18}}
  # The over-the-wall reading of the transport term (envs above), on the fixed start, without and with the
  # forfeit: the probe's three settings at the screening budget, and t25 (the one that grips and lifts)
  # with stage 2's budget.
  search_ppo_ik_overwall:
    kind: rl
    description: "The PPO-IK search's three best settings (t25, t12, t13) on the fixed start with the transport term measured over the wall, without and with the forfeit, 6144 moves each"
    algorithms: [ppo_ik_t25, ppo_ik_t12, ppo_ik_t13]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-forfeit-v0, PandaPickPlaceWallIK-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [ppo_ik_t25], seeds: [100], hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 6144, eval_freq: 768, checkpoint_freq: 1536, estimated_steps_per_s: {ppo_ik_t25: 18, ppo_ik_t12: 18, ppo_ik_t13: 18}}
  search_ppo_ik_overwall_long:
    kind: rl
    description: "Stage 2 on the over-the-wall reading: t25 on the fixed start with the transport term measured over the wall, with and without the forfeit, 49152 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-forfeit-v0, PandaPickPlaceWallIK-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, seeds: [100], hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 49152, eval_freq: 3072, checkpoint_freq: 6144, estimated_steps_per_s: {ppo_ik_t25: 18}}
  # The same search effort for the other variants: 30 trials each of about the mean wall time of a trial of
  # search_ppo_ik (5.0 min, evaluation included; 30 trials took 2.5 CPU-hours), at the end-to-end rates of
  # the committed quick runs (2 workers): TD3-IK 20 moves/s, PPO joint 340 steps/s, TD3 joint 80 steps/s
  # over 40k steps with 10k random ones (28k steps in 5 min). Eight evaluations per trial, as in search_ppo_ik.
  # The TD3-IK search's first five trials, run on the fixed start with the straight-line transport before the
  # searches moved to the over-the-wall reading (see the searches above)
  search_td3_ik:
    kind: rl
    description: "The TD3-IK search's first five trials on the fixed start with the straight-line transport, under ppo_ik_t25's reward weights, seed 100, 6000 moves each"
    algorithms: [td3_ik_t00, td3_ik_t01, td3_ik_t02, td3_ik_t03, td3_ik_t04]
    envs: [PandaPickPlaceWallIK-shaped-fixed-v0]
    thesis_ids: ["Fig 4.4"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [td3_ik_t00], seeds: [100], hyperparams: {td3_ik_t00: {learning_starts: 8, batch_size: 8}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 6000, eval_freq: 750, checkpoint_freq: 1500, estimated_steps_per_s: {td3_ik: 11}}
  search_td3_ik_overwall:
    kind: rl
    description: "Issue 13's search: 30 random TD3-IK settings on the fixed start with the transport over the wall, under ppo_ik_t25's reward weights, seed 100, 6000 moves each"
    algorithms: [td3_ik]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.4"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [td3_ik_t00], seeds: [100], hyperparams: {td3_ik: {learning_starts: 8, batch_size: 8}}}
      # the first five trials on the straight-line reading took 6-12 min each (10.6 moves/s on average, beside one other job)
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 6000, eval_freq: 750, checkpoint_freq: 1500, estimated_steps_per_s: {td3_ik: 11}}
  search_ppo_joint:
    kind: rl
    description: "Issue 13's search: 30 random PPO joint-control settings on the fixed start with the transport over the wall, under ppo_ik_t25's reward weights, seed 100, 100k steps each"
    algorithms: [ppo_joint]
    envs: [PandaPickPlaceWall-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_joint, algorithms: [ppo_joint_t00], seeds: [100], hyperparams: {ppo_joint: {n_steps: 128, batch_size: 64, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 100000, eval_freq: 12500, checkpoint_freq: 25000, estimated_steps_per_s: {ppo_joint: 340}}
  search_td3_joint:
    kind: rl
    description: "Issue 13's search: 30 random TD3 joint-control settings on the fixed start with the transport over the wall, under ppo_ik_t25's reward weights, seed 100, 28k steps each"
    algorithms: [td3_joint]
    envs: [PandaPickPlaceWall-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.4"]
    profiles:
      smoke: {<<: *smoke_joint, algorithms: [td3_joint_t00], seeds: [100], hyperparams: {td3_joint: {learning_starts: 128, batch_size: 32}}}
      medium: {<<: *quick, seeds: [100], n_eval_episodes: 10, total_timesteps: 28000, eval_freq: 3500, checkpoint_freq: 7000, estimated_steps_per_s: {td3_joint: 95}}

  # ---------------------------------------------------------------------------------------------------
  # Issue 37: why no agent learns the task. One experiment per hypothesis, on seeds no reported run uses
  # (200-202), each with its rule written here before it ran (reproductions/ch4/why_no_learning.py computes
  # the outcome from the records by these rules). The training arms are ppo_ik_t25 (the claim arms' PPO-IK
  # setting) on the claim arms' task (fixed start, transport over the wall) with ONE change each, 4096 moves
  # (a screening budget: 1/12 of a claim arm's), 8 evaluations of 3 episodes (a fixed start's deterministic
  # episodes are all alike). Their baseline is the claim arm itself (ppo_ik, medium, 5 seeds x 49152 moves):
  # no evaluation of it ever succeeds. Rule for a training arm (3 runs needed, else "not resolved"):
  #   "learns the task" if at least 2 of its 3 seeds reach a success rate >= 0.5 in some evaluation
  #   (the change suffices at 1/12 of the budget that the claim arm failed in);
  #   else "lifts more, does not learn" if its mean lift rate over the last 3 evaluations exceeds the claim
  #   arm's mean lift rate over its evaluations at or before 4096 moves;
  #   else "not shown at this budget".
  # H1: the observation (rotations as two columns, TCP->cube and cube->tray, grasp flag) with VecNormalize
  # on the observations: the Euler roll of the top-down grasp jumps by 2 pi between moves.
  why_observation:
    kind: rl
    description: "Issue 37 H1: ppo_ik_t25 on the claim arms' task with the relative observation (no branch cut) and VecNormalize on observations, 4096 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-relative-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}, normalize: {ppo_ik_t25: {norm_obs: true}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 4096, eval_freq: 512, checkpoint_freq: 1024,
               normalize: {ppo_ik_t25: {norm_obs: true}}, estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H2: exploration per dimension: the initial policy std 0.05 on position (log -3; the scripted solution
  # with 0.05 position noise still succeeds half the time) and 0.37 on orientation and gripper (log -1,
  # t25's -1.02 rounded); t25's std 0.36 on position is 11 / 17 / 9 cm in x / y / z.
  why_exploration:
    kind: rl
    description: "Issue 37 H2: ppo_ik_t25 on the claim arms' task with an initial std 0.05 on position and 0.37 on orientation and gripper, 4096 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: &per_dim_std {net_arch: {pi: [64, 64], vf: [64, 64]}, activation_fn: tanh, log_std_init: [-3.0, -3.0, -3.0, -1.0, -1.0, -1.0, -1.0]}}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 4096, eval_freq: 512, checkpoint_freq: 1024,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *per_dim_std}}, estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H2's cheap half, no learner: the scripted solution with the noise on one group of dimensions. Rule:
  # "confirmed" (position is the narrow dimension) if at std 0.15, on both starts, position-only noise
  # succeeds less than half as often as orientation-only noise and less than half as often as gripper-only
  # noise; "ruled out" otherwise.
  why_noise_dims:
    kind: task
    description: "Issue 37 H2: the scripted solution's success with Gaussian noise on the position, orientation or gripper entries only"
    algorithms: [scripted_noise_dims]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0, PandaPickPlaceWallIK-shaped-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {seeds: 1, params: {scripted_noise_dims: {noise: [0.15], episodes: 2, groups: [position, gripper]}}, estimated_seconds: 3}
      medium: {seeds: [200], estimated_seconds: 300}
  # H3: the reward's geometry. (a) Returns of hand-written policies: rule "confirmed" (the claim arms'
  # reward misranks the plateaus) if under ppo_ik_t25's weights the strict order success > carry over the
  # tray and hold > carry over the wall and hold > grasp and hold > grip > hover > every crash fails on some
  # start, and under the staged reward it holds on every start; "ruled out" if the claim arms' reward keeps
  # it. (b) Training: ppo_ik_t25's hyperparameters on the staged reward, by the training arms' rule.
  reward_order:
    kind: task
    description: "Issue 37 H3: returns of hand-written policies that stop or crash at each stage, under the claim arms' shaped reward (ppo_ik_t25's weights) and the staged reward"
    algorithms: [handwritten]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0, PandaPickPlaceWallIK-staged-fixed-v0, PandaPickPlaceWallIK-shaped-v0, PandaPickPlaceWallIK-staged-v0]
    thesis_ids: ["Fig 4.3", "Terminations"]
    profiles:
      smoke: {seeds: 1, envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-v0, PandaPickPlaceWallIK-staged-fixed-v0], estimated_seconds: 10}
      medium: {seeds: [200], params: {handwritten: {starts: [0, 1, 2, 3, 4]}}, estimated_seconds: 60}
  why_staged:
    kind: rl
    description: "Issue 37 H3: ppo_ik_t25's hyperparameters on the fixed start with the staged reward, 4096 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 4096, eval_freq: 512, checkpoint_freq: 1024,
               estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H4 (a separate reading, a departure from the thesis, never a default): half the training resets from the
  # scripted grasp, every evaluation from the task's start (eval_env_kwargs). By the training arms' rule.
  why_grasped_start:
    kind: rl
    description: "Issue 37 H4 (departure from the thesis): ppo_ik_t25 on the claim arms' task with half the training resets from the scripted grasp, evaluated from the task's start, 4096 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-shaped-fixed-overwall-grasped-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2}}, eval_env_kwargs: {grasped_start: 0.0}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 4096, eval_freq: 512, checkpoint_freq: 1024,
               eval_env_kwargs: {grasped_start: 0.0}, estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H1 + H2 + H3 together (the candidate default for the claim arms' rerun, a faithful reading): the relative
  # observation with VecNormalize, the per-dimension std and the staged reward. By the training arms' rule.
  why_combined:
    kind: rl
    description: "Issue 37 H1+H2+H3: ppo_ik_t25's hyperparameters with the relative observation, VecNormalize, the per-dimension std and the staged reward, 4096 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: *per_dim_std}}, normalize: {ppo_ik_t25: {norm_obs: true}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 4096, eval_freq: 512, checkpoint_freq: 1024,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *per_dim_std}}, normalize: {ppo_ik_t25: {norm_obs: true}}, estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H5, budget (asked only after the others). (a) No new runs: is the claim arm's return still rising at the
  # end of its hour? Rule: per seed, the least-squares slope of the evaluation return against moves over the
  # second half of the run; "still rising" if the one-arm Student-t 95 % interval of the mean slope (5 seeds)
  # lies above 0, "flat or falling" if it lies below +1 return per 10k moves (no rise that would matter within
  # the remaining thesis-scale budget), else "not resolved". (b) The candidate default (H1+H2+H3, why_combined's
  # setting) at four times the screening budget, 16384 moves (a third of a claim arm's), by the training arms'
  # rule with the claim arm's lift rate at <= 16384 moves as its baseline.
  why_budget:
    kind: rl
    description: "Issue 37 H5: why_combined's setting (relative observation, VecNormalize, per-dimension std, staged reward) with 16384 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: *per_dim_std}}, normalize: {ppo_ik_t25: {norm_obs: true}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 16384, eval_freq: 1024, checkpoint_freq: 2048,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *per_dim_std}}, normalize: {ppo_ik_t25: {norm_obs: true}}, estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H6, the landscape an exploring learner sees (found from why_budget's runs: their deterministic policy drifts
  # *away* from progress, return -0.70 to -0.86 over 16384 moves, never near the cube). Hypothesis: under the
  # staged reward the heavy crash penalty (5 early, "heavily penalized") makes every step from the zero action
  # towards the cube lose return under exploration noise (noisy targets near the cube and the table crash),
  # so a policy-gradient learner is pushed away from the cube however long it trains; the claim arms' shaped
  # reward (crash 1.1, approach 4.9 per metre, grasp bonus 7.4) does not push it away. No learner: blend_sweep
  # on the two rewards (fixed start), 30 episodes per blend, paired by episode across blends. Rule: the paired
  # difference of the return at blend 0.25 minus blend 0 under the staged reward with the per-dimension noise
  # (the arms of why_combined and why_budget), Student-t 95 % interval over the 30 episodes: "confirmed" if it
  # lies below 0, "ruled out" if above 0, else "not resolved"; the other three (reward, noise) pairs and the
  # whole path are shown, not judged.
  why_landscape:
    kind: task
    description: "Issue 37 H6: the noisy return from the zero action to the scripted solution, staged and shaped reward, two exploration noises"
    algorithms: [blend_perdim, blend_t25, blend_quiet]
    envs: [PandaPickPlaceWallIK-staged-fixed-v0, PandaPickPlaceWallIK-shaped-fixed-overwall-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {seeds: 1, algorithms: [blend_perdim], params: {blend_perdim: {blend: [0.0, 1.0], episodes: 1}}, estimated_seconds: 5}
      medium: {seeds: [200], estimated_seconds: 240}
  # H6's fix, added after why_landscape's first four records (blend_perdim and blend_t25): under the per-dimension
  # noise the zero action itself crashes or times out in 37 % of the episodes and the scripted solution in 80 %,
  # most of it from the orientation noise (0.37 of the action range is 0.58 rad of roll or pitch). The fix
  # candidate: quiet exploration on every dimension the grasp is narrow in (std 0.05 on position, roll and pitch,
  # 0.135 on yaw), 0.37 on the gripper (open or closed is a sign: it must explore). (a) blend_quiet on the same
  # path (why_landscape above), rule: "the fix removes the push" if under the staged reward the return at blend
  # 0.25 minus blend 0 has its Student-t 95 % interval above 0, "it does not" if below, else "not resolved".
  # (b) A training arm, why_budget's setting with the quiet std, 16384 moves, by the training arms' rule with
  # the claim arm's lift rate at <= 16384 moves as its baseline.
  why_quiet:
    kind: rl
    description: "Issue 37 H6 fix: why_budget's setting with quiet exploration (std 0.05 on position, roll and pitch, 0.135 on yaw, 0.37 on the gripper), 16384 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: &quiet_std {net_arch: {pi: [64, 64], vf: [64, 64]}, activation_fn: tanh, log_std_init: [-3.0, -3.0, -3.0, -3.0, -3.0, -2.0, -1.0]}}}, normalize: {ppo_ik_t25: {norm_obs: true}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 16384, eval_freq: 1024, checkpoint_freq: 2048,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *quiet_std}}, normalize: {ppo_ik_t25: {norm_obs: true}}, estimated_steps_per_s: {ppo_ik_t25: 12}}
  # H7, VecNormalize on a fixed start (found after why_quiet's runs, by short unrecorded probes on seed 0: with
  # the quiet std and no VecNormalize the deterministic policy's last move came 10 cm closer to the cube in
  # 6144 moves on either observation, with VecNormalize on the observations it did not move closer on either).
  # Hypothesis: on the fixed start some observation entries barely vary (why_quiet's saved statistics: the
  # resting cube's pose entries have a running std of about 3e-4), so VecNormalize scales the resting cube's
  # physics jitter up to unit size and a nudge of the cube to the clip value (10): the policy's inputs are
  # noise. Test: why_quiet's setting without VecNormalize, with the claim arm's budget (49152 moves; these
  # quiet runs move at about 70 moves/s). Rules: (a) the training arms' rule, with the claim arm's whole run
  # as its baseline; (b) "confirmed" if the return over the last 3 evaluations at or before 16384 moves,
  # why_raw - why_quiet (same reward, unpaired, Welch 95 %), lies above 0, "ruled out" if below, else "not
  # resolved".
  why_raw:
    kind: rl
    description: "Issue 37 H7: why_quiet's setting (relative observation, staged reward, quiet exploration) without VecNormalize, 49152 moves"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: *quiet_std}}}
      medium: {<<: *quick, seeds: [200, 201, 202], n_eval_episodes: 3, total_timesteps: 49152, eval_freq: 1024, checkpoint_freq: 4096,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *quiet_std}}, estimated_steps_per_s: {ppo_ik_t25: 60}}

  # H8, a tilted grasp (found while ppo_ik_staged's first seed ran, by an unrecorded probe of its checkpoint at
  # about 100k moves: its deterministic policy grips the cube from move 4 on with roll -10.5 and pitch +7.6
  # degrees off top-down, and keeps returning about 1.0, the grip stage, from 37k moves on; raising its own grip
  # pose by 2 or 5 cm loses the grip without noise, and in 17 and 19 of 20 tries with the quiet noise, where the
  # scripted grip lifts in 16 and 19 of 20). Hypothesis: the staged reward's grip stage pays for any closure
  # with both fingers on the cube, also a tilted one from which no lift holds, so the learner settles on a grip
  # the next stage cannot follow, and nothing pays it to level the grasp first. Test (no learner): tilt_quiet on
  # the fixed start, angles -15 to +15 degrees, 20 episodes per angle and axis. Rule: "confirmed" if on some
  # axis there is an angle at which the grip stage is reached in >= 80 % of the episodes and the cube is held
  # after the lift in <= 20 %, while at 0 degrees it is held in >= 80 %; "ruled out" if at every angle where
  # the grip is reached in >= 80 % it is held in >= 50 %; else "not resolved".
  why_grasp_tilt:
    kind: task
    description: "Issue 37 H8: the scripted grasp with its roll or pitch tilted, then a 5 cm lift under quiet noise: is the grip stage paid for grasps that cannot lift?"
    algorithms: [tilt_quiet]
    envs: [PandaPickPlaceWallIK-staged-fixed-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {seeds: 1, params: {tilt_quiet: {tilt: [0.0, -10.0], axes: [roll], episodes: 1}}, estimated_seconds: 5}
      medium: {seeds: [200], estimated_seconds: 60}

  # H9, a false grip (after why_grasp_tilt ruled H8 out: every tilted grasp lifted). The probe's rollout of
  # ppo_ik_staged's first seed closes the gripper at move 3, 2.5 cm above the cube's top (no grip), and
  # descends with it closed at move 4 to a TCP height 1.6 cm above the scripted grasp's, where the grip stage
  # registers. Hypothesis: the grip check (gripper closed, both fingers touching the cube) also holds for closed
  # fingers pressed onto the cube's top face, a "grip" from which no lift can follow. Test (no learner):
  # descent_quiet on the fixed start, 20 episodes per case. Rule: "confirmed" if at some height the closed
  # descent reaches the grip stage in >= 80 % of the episodes and the cube is held after the lift in <= 20 %,
  # while the open descent at the scripted height is held in >= 80 %; "ruled out" if the closed descent reaches
  # the grip stage in at most 20 % of the episodes at every height; else "not resolved".
  why_closed_descent:
    kind: task
    description: "Issue 37 H9: the gripper closed before the descent onto the cube, or open, then a 5 cm lift under quiet noise: do closed fingers on the cube's top count as a grip?"
    algorithms: [descent_quiet]
    envs: [PandaPickPlaceWallIK-staged-fixed-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {seeds: 1, params: {descent_quiet: {dz_cm: [1.5], episodes: 1}}, estimated_seconds: 5}
      medium: {seeds: [200], estimated_seconds: 60}

  # H10, the release cliff. Found by an unrecorded probe: ppo_ik_staged's seed 0 (grip fix), trained on from its
  # final model (147,456 moves) for another 120k moves, rose from return 4.02 to about 5.5 (the carry stage's
  # ceiling) and stayed there: its policy ends every episode holding the cube low inside the tray, the gripper
  # pitched about 13 degrees. Opened there, one finger stays on the cube, so the success state (at rest, no finger
  # touching) is not reached, and the staged reward puts the open gripper with the cube in the tray in the reach
  # stage (Phi about 1): the release move pays about -5.9 where holding pays -0.1, and success (+10) pays only
  # if a later move leaves the cube untouched (opened a move earlier and then moved up, the same policy succeeds,
  # return 8.6). Hypothesis: from the carry plateau the release is a cliff, not a step. Test (no learner):
  # release_quiet on the fixed start, on the claim arms' env and on the same env with a placed stage (place 8.5,
  # between carry 7 and success 10), the same seeds and noise draws. Rule: "confirmed" if on the claim arms' env
  # some case leaves the cube inside the tray after the release move in >= 80 % of the episodes, reaches success
  # in that move in <= 20 %, and its release move's mean reward is below -3 (most of the carry stage's value taken
  # back), while on the placed-stage env the same case's mean release reward is above 0; "ruled out" if on the
  # claim arms' env every case that leaves the cube inside the tray in >= 80 % reaches success in the release move
  # in >= 80 % (the release pays at once); else "not resolved".
  why_release:
    kind: task
    description: "Issue 37 H10: the scripted carry, then a release in the tray (pitch tilted, heights) under quiet noise, without and with a placed stage: does releasing the cube pay?"
    algorithms: [release_quiet]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-between-v0, PandaPickPlaceWallIK-staged-fixed-relative-between-place-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {seeds: 1, params: {release_quiet: {pitch: [0.0, 15.0], dz_cm: [0.0], episodes: 1}}, estimated_seconds: 10}
      medium: {seeds: [200], estimated_seconds: 180}

  # H9 (b): the PPO-IK claim arm's first run, made before H9 was found, on the touch check (the grip check the
  # records before it used): ppo_ik_staged's medium definition then, unchanged (same config, same hash), its
  # seed 0 moved here from ppo_ik_staged when that arm moved to H9's fix. No rule was set before it ran: the
  # report shows how long it stays at the grip stage and when it first lifts.
  why_false_grip:
    kind: rl
    description: "Issue 37 H9 (b): the PPO-IK claim arm's first run (seed 0) on the touch grip check, before H9's fix"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: *quiet_std}}}
      medium: {<<: *quick, seeds: [0], n_eval_episodes: 10, total_timesteps: 147456, eval_freq: 9216, checkpoint_freq: 18432,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *quiet_std}}, estimated_steps_per_s: {ppo_ik_t25: 40}}

  # H10 (b): the PPO-IK claim arm's first run with H9's fix, at the first arms' hour: ppo_ik_staged's medium
  # definition then, unchanged (same config, same hash), its seed 0 moved here from ppo_ik_staged when that arm
  # moved to H10's fix. No rule was set before it ran: the report shows when it first lifts and where it ends.
  why_one_hour:
    kind: rl
    description: "Issue 37 H10 (b): the PPO-IK claim arm's first run (seed 0) with the grip fix, before the placed stage, at the first arms' hour"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-between-v0]
    thesis_ids: ["Fig 4.3"]
    profiles:
      smoke: {<<: *smoke_ik, hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: *quiet_std}}}
      medium: {<<: *quick, seeds: [0], n_eval_episodes: 10, total_timesteps: 147456, eval_freq: 9216, checkpoint_freq: 18432,
               hyperparams: {ppo_ik_t25: {policy_kwargs: *quiet_std}}, estimated_steps_per_s: {ppo_ik_t25: 40}}

  # ---------------------------------------------------------------------------------------------------
  # The claim arms on issue 37's reading (medium only): the faithful fixes the root-cause section found, for
  # every variant alike, each variant otherwise with its search's best setting as the first claim arms above:
  # the staged reward (H3: crashes keep no progress, the stages ordered), the relative observation (H1: no
  # branch cut, relative vectors, a grasp flag), no VecNormalize (H7: on the fixed start it turns the resting
  # cube's jitter into input noise), and on the IK env quiet exploration (H6/H2: std 0.05 on position, roll
  # and pitch, 0.135 on yaw, 0.37 on the gripper; the first arms' 0.36 on every dimension crashes 83 % of
  # the zero action's episodes), and a grip only with the cube between the fingers (H9: closed fingers pressed
  # onto the cube's top counted as a grip, and the first run of ppo_ik_staged sat on that false grip from 37k to
  # 110k moves; that run is why_false_grip's), and a placed stage (H10: releasing the cube in the tray short of the
  # success state took back the carry stage's value; the first run with H9's fix is why_one_hour's). The joint-control arms keep their searches' exploration
  # (joint-space noise, for which no per-dimension reading was tested). Budgets as the first arms', PPO at least
  # PPO-IK's wall-clock time. The report's figures follow this reading once its records exist (common.reading).
  ppo_ik_staged:
    kind: rl
    description: "PPO-IK claim arm on issue 37's reading: ppo_ik_t25, staged reward, relative observation, quiet exploration, no VecNormalize, grip between the fingers, placed stage (Fig 4.3, smoothness, terminations)"
    algorithms: [ppo_ik_t25]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-between-place-v0]
    thesis_ids: ["Fig 4.3", "Smoothness", "Terminations"]
    profiles:
      smoke: {<<: *smoke_ik, policy: {ppo_ik_t25: "agents.bounded_policy:BoundedMeanPolicy"},
              hyperparams: {ppo_ik_t25: {n_steps: 8, batch_size: 8, n_epochs: 2, policy_kwargs: &open_std {<<: *quiet_std, clip_mean_dims: [6], fixed_std: [null, null, null, null, null, null, 0.6]}}}}
      # Twice the first arms' moves (147456, about an hour at 40 moves/s): the first run with H9's fix
      # (why_one_hour) first lifted at 101k moves and was still rising at 147k, and the probe behind H10 reached
      # the carry stage's ceiling at about 230k. H11's fix, the gripper's mean kept in the box and its std kept
      # at 0.6 (agents.bounded_policy), so that "open" stays a draw within two std of any mean the policy can
      # reach (the probe's policy had mean -1.9 and std 0.26 there: a 7-sigma draw). The bound is the clip with a
      # one-sided gradient (clip_mean_dims), not tanh: from the same plateau, tanh's mean sat at -0.99 for 83k
      # moves without a release, the clip's learnt it in 37k (H11 (b)). The noisier gripper makes moves slower
      # (more gripper motions): about 20-32 moves/s measured beside other jobs before the runs; the runs themselves,
      # alone on a core beside the chapter 3 sweep: 48.7 and 48.8 moves/s (seeds 0 and 1, 6,050 and 6,048 s).
      medium: {<<: *quick, seeds: 5, n_eval_episodes: 10, total_timesteps: 294912, eval_freq: 9216, checkpoint_freq: 18432,
               policy: {ppo_ik_t25: "agents.bounded_policy:BoundedMeanPolicy"},
               hyperparams: {ppo_ik_t25: {policy_kwargs: *open_std}},
               estimated_steps_per_s: {ppo_ik_t25: 48}}
  ppo_joint_staged:
    kind: rl
    description: "PPO claim arm on issue 37's reading: ppo_joint_t27, staged reward, relative observation, no VecNormalize, grip between the fingers, placed stage (Fig 4.3, smoothness)"
    algorithms: [ppo_joint_t27]
    envs: [PandaPickPlaceWall-staged-fixed-relative-between-place-v0]
    thesis_ids: ["Fig 4.3", "Smoothness"]
    profiles:
      smoke: {<<: *smoke_joint, algorithms: [ppo_joint_t27], hyperparams: {ppo_joint_t27: {n_steps: 128, batch_size: 64, n_epochs: 2}}, normalize: {ppo_joint_t27: {norm_obs: false}}}
      # at least PPO-IK's wall time: its seeds 0-1 took 6,050 s (294912 moves at 48.7 moves/s, beside the chapter 3
      # sweep), so 4800 rollouts of 512 steps take 6,590 s at the fastest rate of the first PPO arm's five runs
      # (283-373 steps/s for 1044480 steps, also beside other work) and 8,680 s at the slowest; 16 evaluations as there
      medium: {<<: *quick, seeds: 5, n_eval_episodes: 10, total_timesteps: 2457600, eval_freq: 153600, checkpoint_freq: 307200,
               normalize: {ppo_joint_t27: {norm_obs: false}}, estimated_steps_per_s: {ppo_joint_t27: 270}}
  td3_ik_staged:
    kind: rl
    description: "TD3-IK claim arm on issue 37's reading: td3_ik_t01, staged reward, relative observation, quiet exploration noise, grip between the fingers, placed stage (Fig 4.4, smoothness)"
    algorithms: [td3_ik_t01]
    envs: [PandaPickPlaceWallIK-staged-fixed-relative-between-place-v0]
    thesis_ids: ["Fig 4.4", "Smoothness"]
    profiles:
      smoke: {<<: *smoke_ik, algorithms: [td3_ik_t01], policy: {td3_ik_t01: "agents.bounded_policy:BoundedTD3Policy"},
              hyperparams: {td3_ik_t01: {learning_starts: 8, batch_size: 8, action_noise: &open_noise {type: normal, sigma: [0.05, 0.05, 0.05, 0.05, 0.05, 0.135, 0.6]},
                                         policy_kwargs: &open_actor {net_arch: [400, 300], clip_action_dims: [6]}}}}
      # about an hour a run: the first arm's 32000 moves took 32-33 min, its moves mostly the IK env's physics,
      # which quiet targets shorten; 64000 moves. Measured: 22.8 and 25.2 moves/s (seeds 0 and 1, 2,813 and 2,536 s,
      # beside the chapter 3 sweep; about 12 moves/s over the 10000 random moves of learning_starts, 21-33 after)
      # H11's fix as PPO-IK's: the gripper's noise is 0.6, and the actor's gripper output ends in the clip with a
      # one-sided gradient instead of TD3's tanh (agents.bounded_policy.BoundedTD3Policy; H11 (b): tanh saturates)
      # H16, the trust region (written before its first run, after H13-H15 and H4 (c) found PPO-IK's policy at a
      # fixed point 3 cm in front of the wall, where success needs a 17 cm move, about 9 of its std, in a few
      # states): PPO's clipped update moves the mean a fraction of a std per update, and the std must stay small
      # for the grasp. TD3's actor follows the critic's gradient with no trust region. Test: this arm, 3 seeds.
      # Rule: "supported" if some evaluation succeeds in >= 50 % of its episodes in >= 2 of 3 seeds; "not
      # supported" if no evaluation of any seed succeeds once; else "not resolved". A support is not a
      # confirmation: TD3 differs from PPO in more than the trust region (off-policy, a learnt critic).
      medium: {<<: *quick, seeds: 3, n_eval_episodes: 10, total_timesteps: 64000, eval_freq: 4000, checkpoint_freq: 8000,
               policy: {td3_ik_t01: "agents.bounded_policy:BoundedTD3Policy"},
               hyperparams: {td3_ik_t01: {action_noise: *open_noise, policy_kwargs: *open_actor}},
               estimated_steps_per_s: {td3_ik_t01: 24}}
  td3_joint_staged:
    kind: rl
    description: "TD3 claim arm on issue 37's reading: td3_joint_t17, staged reward, relative observation, no VecNormalize, grip between the fingers, placed stage (Fig 4.4, smoothness)"
    algorithms: [td3_joint_t17]
    envs: [PandaPickPlaceWall-staged-fixed-relative-between-place-v0]
    thesis_ids: ["Fig 4.4", "Smoothness"]
    profiles:
      smoke: {<<: *smoke_joint, algorithms: [td3_joint_t17], hyperparams: {td3_joint_t17: {learning_starts: 128, batch_size: 32}}, normalize: {td3_joint_t17: {norm_obs: false}}}
      medium: {<<: *quick, seeds: 3, n_eval_episodes: 10, total_timesteps: 140000, eval_freq: 8750, checkpoint_freq: 35000,
               normalize: {td3_joint_t17: {norm_obs: false}}, estimated_steps_per_s: {td3_joint_t17: 36}}
