"""What the learners train on: MuJoCo task settings, the Panda pick-and-place task, image data sets."""
