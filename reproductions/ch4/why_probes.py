"""The report's root-cause entries H11-H15, H4 (c) and H17 (issue 37), found and decided by unrecorded probes.

Each probe started from a saved policy of a claim-arm run on this reading, or ran scripted moves on the claim
arms' env, and is short (minutes to tens of minutes). Its rule was written into its script before the run, and
the outcome is the probe's own output. These numbers are not drawn from committed records, which is why this
module holds them as text. An entry whose fix became the claim arms' setting names the test that covers the fix.
Entries are ``(name, what was seen and the hypothesis, test and outcome)``, as in
:func:`reproductions.ch4.why_no_learning.section`.
"""

from __future__ import annotations

H11 = (
    "H11, the open command out of reach.",
    "Found by unrecorded probes after H10's fix: the same policy, trained on with the placed stage, stays at the "
    "carry ceiling, because the gripper's mean after the grip sits at -1.1 (at 147k moves) to -1.9 (at about "
    "260k) with std 0.26-0.29, beyond the action's bound where the clip hides it: \"open\" (> 0) is a 4- to "
    "7-sigma draw, about 1e-5 to 1e-13 a move, so the release is never tried whatever it pays. With the "
    "gripper's mean bounded by tanh and its std kept at 0.6 (`agents.bounded_policy.BoundedMeanPolicy`), the "
    "same policy's training episodes succeed from its first 9k moves on (27 of 1,214 episodes there, 6-8 % from "
    "30k to 83k moves), but its deterministic policy had not taken the release up after 83k moves (return "
    "5.2-5.4, the carry ceiling): its gripper's mean sits at -0.99 there, where the tanh passes on about 2 % of "
    "the gradient. A second unrecorded probe from the same plateau with one change, the mean clipped to the box "
    "with a one-sided gradient (`clip_mean_dims`: inside the box all of the gradient, outside it only what pulls "
    "the mean back) instead of tanh, had its rule written before the run: if the deterministic evaluation's "
    "return exceeds the carry ceiling (6.0 or more) in 2 consecutive evaluations within about 70k moves, a bound "
    "that keeps the gradient is what the release needed; if it stays at or below 5.5 throughout, it is not. "
    "Outcome: met at 37k moves. The gripper's mean at the last moves rose from -0.9 to -0.3 within 28k moves, "
    "the deterministic policy succeeded at 37k and 46k moves (returns 8.63 and 8.74; at 55k, when the probe was "
    "stopped, it opened a move early and returned 4.82), and 41-56 % of the training episodes succeeded from 37k "
    "moves on. Hypothesis: the release is not learnt because it is not explored, and, once explored, because "
    "the bound passes too little of the gradient to learn it.",
    "the claim arms on this reading, with the fix on the IK env (PPO-IK: `BoundedMeanPolicy` with the clip; "
    "TD3-IK: gripper noise 0.6, and its actor's gripper output ends in the same clip instead of TD3's tanh, "
    "`BoundedTD3Policy`), by their target below. In joint control the gripper command is given every 0.05 s, "
    "where a few per cent chance of opening a step would drop a carried cube within a second, so the joint arms "
    "keep their own exploration. The policy option is tested (`tests/test_bounded_policy.py`: SB3's numbers when "
    "off, both bounds and the clip's one-sided gradient, the fixed std, TD3's actor, save and load).",
)

H12 = (
    "H12, a wedged cube.",
    "Seen in H11's probe: the plateau policy's own deterministic episode ends with the cube wedged between the "
    "fingers, one finger at its open stop, where opening leaves the cube held (even at 400 N). Hypothesis: the "
    "gripper's geometry, not the policy, keeps the release from freeing the cube.",
    "an unrecorded check with no learner and no rule written before it: the same moves with the policy's own "
    "exploration noise, opened at the last move. In 37 episodes with the cube held, the release frees it in 24; "
    "with the fingers coupled by a gear constraint (tried only in the check, not in the code), in 29 of 38. Read "
    "as **not a cause**: the wedge belongs to one trajectory, and no fix followed.",
)

H13 = (
    "H13, a drop every twenty moves.",
    "Found by reading the PPO-IK claim arm's seed 0 on this reading (H11's fix; below): from its first lift at "
    "82,944 moves it lifts in every evaluation, but its return falls from 3.28 to 1.87, the cube held low near "
    "its start. The gripper's std, kept at 0.6 so that the release is explored (H11), makes an accidental open "
    "4.8 % a move at the mean's bound -1. A scripted check (12 episodes each) put an open and re-close at about "
    "-2.1 at a 2.7 cm hover and -3.1 at the carry height. Hypothesis: the release exploration H11 needs is also "
    "a drop every twenty moves during the carry, which keeps a policy trained from scratch at a low hover.",
    "an unrecorded probe: two continuations of seed 0's best model (82,944 moves, its first lift), the same "
    "seeds, 55,296 moves each, one change: the gripper's std 0.6 (the control) or 0.3 (an accidental open "
    "0.04 % a move). Rule before the run: **supported** if with 0.3 the deterministic return reaches 4.5 or more "
    "(the held stage with at least 3/8 of the transport done: a carry, not a hover) in at least 2 of its 6 "
    "evaluations while the control stays below 4.5 in all of them; **ruled out** as the hover's cause if 0.3 "
    "stays below 4.5 in all 6. Outcome: **ruled out** at this budget. With 0.3 the returns were 3.02-3.81; the "
    "highest came at the last evaluation, with the cube 0.325 m from the tray. The control's were 3.09-3.58. "
    "With the smaller std more training episodes lift (86 % against 61 % over the last 9k moves), but none "
    "succeeds in either. The arms' gripper std stays 0.6.",
)

H14 = (
    "H14, out of moves.",
    "Found by rolling out the same best model. The deterministic policy descends to the grasp in five moves of "
    "about 7 cm (the scripted solution takes two), grips at the fifth and lifts on the last three. In 80 "
    "episodes with its own noise, the cube first leaves the table at move 5, 6 or 7 of 8 in 36 of the 37 that "
    "lift. That leaves at most two moves for a carry that takes the scripted solution four. Hypotheses: (a) the "
    "8-move budget (the thesis's: \"up to 8 moves\"), not the carry, is what stops the policy; (b) the position "
    "std (0.04 in action units, 1.2-1.9 cm a move) is too small to explore a faster approach.",
    "(a) an unrecorded probe with no learner: the same deterministic episode, given 16 moves (the time feature "
    "held at its last value). Rule before the run: **supported** if past move 8 the held cube goes on towards "
    "the tray (D below 0.25 m, or over the wall); **ruled out** if D stays at 0.35 m or more. Outcome: **ruled "
    "out**. The policy settles at a fixed point 3 cm in front of the wall, the cube at the crest's height, and "
    "from move 12 on D stays at 0.369 m. (b) an unrecorded probe: H13's control with one change, the position "
    "dimensions' learnt std reset to 0.1. Rule before the run: **supported** if its deterministic evaluation "
    "ends with D at 0.30 m or less, or a return of 4.5 or more, in at least 2 of its 6 evaluations (the control "
    "never: D 0.37-0.45 m); **not supported** if it never does. Outcome: **not supported**. D was 0.41-0.63 m "
    "and the return at most 3.35. The first lift in the evaluation came no sooner (move 6 or 7, or none), and the "
    "training episodes' lift rate fell to 14-29 % (the control's: 44-64 %). A larger position std loses the grasp "
    "(H2 (a): position is the narrow dimension) before it finds a faster approach.",
)

H15 = (
    "H15, the crest as a trap.",
    "After H14 (a): the policy's fixed point holds the cube at the height of the transport distance's crest "
    "(the cube's centre 2 cm above the wall's top plus half the cube), just in front of the wall. Going higher "
    "makes D grow. Hypothesis: crossing at the crest's height crashes into the wall, so the potential's "
    "shortest route leads into a crash and the policy stops short of it.",
    "an unrecorded probe with no learner: the scripted grasp, a lift to the crest's height plus 0, 3, 6, 10 or "
    "15 cm in front of the wall, then one move 17 cm across it; 20 episodes per height with the plateau policy's "
    "noise, and one without. Rule before the run: **supported** if the crossing from the crest's height crashes "
    "in at least 50 % of the noisy episodes, one from 6 cm or more higher in at most 10 %, and the lift to that "
    "height raises D; **ruled out** if the crossing from the crest's height crashes in at most 10 %. Outcome: "
    "**ruled out**. No crossing crashed at any height (0 of 20 each), and 19 of 20 from the crest's height "
    "kept the cube held. That crossing takes D from 0.36 m to 0.22 m, worth about +0.95 of the carry stage. "
    "It is one move of 17 cm in y, about 9 of the policy's std there, and a step that no noise of the policy "
    "explores.",
)


H4C = (
    "H4 (c), grasped starts from the plateau.",
    "After H13-H15, H4's reading (a departure from the thesis, never a default) was asked again, from the "
    "plateau rather than from scratch: the recorded H4 arm (`why_grasped_start`, above) ran only a screening budget. "
    "Hypothesis: once half the training episodes start with the cube grasped and lifted, the carry pays and "
    "the policy learns it, and with it an approach fast enough to leave moves for it.",
    "an unrecorded probe: H13's control with one change, half of the training resets from the scripted grasp "
    "(`grasped_start` 0.5), evaluated from the task's start as always. Rule before the run: **supported** if its "
    "deterministic evaluation ends with D at 0.30 m or less, or a return of 4.5 or more, in at least 2 of its "
    "6 evaluations, or succeeds once; **not supported** if none of that happens. Outcome: **not supported**. D "
    "was 0.47-0.54 m and the return 2.52-2.91. No training episode succeeded, from either start (0 of about "
    "8,600, half of them from the grasp). From the grasp, the policy carries the cube back towards its fixed "
    "point in front of the wall: a policy that has learnt the plateau does not unlearn it in 55k moves.",
)


H17 = (
    "H17, too large or too noisy a step.",
    "Seen in both of PPO-IK's claim-arm seeds (`ppo_ik_t25`: learning rate 2.2e-4, 256 moves a rollout, "
    "minibatches of 64, 5 epochs, clip 0.3): at every evaluation the clip fraction is 0.15-0.50 and the "
    "approximate KL 0.03-0.19, so up to half of a minibatch carries no gradient. That is because the position "
    "std is only about 0.04, so a small change of the mean moves the probability ratio far. Hypothesis: PPO's steps are too "
    "large (a) or too noisy (b) to climb past the fixed point in front of the wall.",
    "two unrecorded probes with H13's protocol (the claim arm's seed 0 best model at 82,944 moves, 55,296 moves "
    "on, 6 deterministic evaluations, the same seeds; H13's arm A, the claim arm's exact setting, is the "
    "control: return 3.09-3.58, D 0.37-0.45 m), one change each: (a) `target_kl` 0.01, so SB3 stops an update's "
    "epochs once the approximate KL passes 0.015; (b) 2,048 moves a rollout and minibatches of 512, 8 times "
    "each. Rule before the run, per probe, H14 (b)'s: **supported** if the deterministic evaluation ends with D "
    "at 0.30 m or less, or a return of 4.5 or more, in at least 2 of its 6 evaluations, or succeeds once; **not "
    "supported** if none of that happens. Outcome: **not supported** for both. (a) brought the clip fraction "
    "down to 0.04-0.10 and the KL to 0.008-0.027; D was 0.43-0.48 m and the return 2.87-3.14. (b) had a clip "
    "fraction of 0.09-0.18 and a KL of 0.021-0.037; D was 0.40-0.51 m and the return 2.71-3.40. Neither had a "
    "training episode that succeeded (0 of about 6,950 each), and 41-57 % of them lifted the cube (the control's: "
    "44-64 %). A smaller or steadier step keeps the policy at the same fixed point. As with H16, the limit is "
    "not in how far PPO moves per update.",
)

#: H11-H15 and H4 (c), in reading order, before H16 (a recorded arm); H17 follows H16
PROBE_HYPS = (H11, H12, H13, H14, H15, H4C)
LATE_PROBES = (H17,)
