"""Chapter 4: RL-IK on the Panda pick-and-place task over a wall, and the suicidal naive reward (Section 2.1.4.2)."""
