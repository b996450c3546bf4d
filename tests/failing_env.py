"""An env that raises part-way, to test that a failing job is recorded and the sweep goes on."""

from gymnasium.envs.classic_control.pendulum import PendulumEnv


class FailingPendulum(PendulumEnv):
    FAIL_AT = 150

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._steps = 0

    def step(self, action):
        self._steps += 1
        if self._steps >= self.FAIL_AT:
            raise RuntimeError(f"simulated crash at env step {self._steps}")
        return super().step(action)


class NaNRewardPendulum(PendulumEnv):
    """Rewards turn NaN from step ``NAN_FROM`` on: an off-policy learner's loss goes non-finite."""

    NAN_FROM = 150

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._steps = 0

    def step(self, action):
        self._steps += 1
        obs, reward, terminated, truncated, info = super().step(action)
        return obs, float("nan") if self._steps >= self.NAN_FROM else reward, terminated, truncated, info


class ShapedPendulum(PendulumEnv):
    """Pendulum that takes a ``shaped`` mapping of reward weights (and ignores it): an env with nested
    kwargs for the config tests, as the Panda envs have."""

    def __init__(self, shaped: dict | None = None, **kwargs):
        super().__init__(**kwargs)
        self.shaped = dict(shaped or {})
