"""``sttw/NarrowTerrain-v0``: the paper's environment as a ``gymnasium.Env``.

Observation ``Dict(grid=Box(-1, 1, (41, 41)), state=Box(-inf, inf, (10,)))``:
``grid`` is s_A (row i is 0.25 i m ahead of the front contact, column j is
2.5 - 0.125 j m to the left; +1 passable, -1 off the runway, in an obstacle or
hidden), ``state`` is s_B in raw SI units (``sttw.STATE_NAMES``). Action
``Box(-10, 10, (1,))``: the steering torque, N m. One step is 40 ms.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sttw._sttw import GRID_COLS, GRID_ROWS, MAX_STEER_TORQUE_NM, STATE_NAMES, ActionError, CoreEnv
from sttw.terrain import TerrainLike, load_terrain

# Episode seeds drawn by reset(seed=None) are below this (the core takes u64).
SEED_BOUND = 2**63


def observation_space() -> spaces.Dict:
    return spaces.Dict(
        {
            "grid": spaces.Box(-1.0, 1.0, (GRID_ROWS, GRID_COLS), np.float32),
            "state": spaces.Box(-np.inf, np.inf, (len(STATE_NAMES),), np.float32),
        }
    )


def action_space() -> spaces.Box:
    return spaces.Box(-MAX_STEER_TORQUE_NM, MAX_STEER_TORQUE_NM, (1,), np.float32)


def torque_of(action: Any) -> float:
    """The one torque in ``action`` (shape (1,) or a scalar), as a float; a wrong
    shape or a non-number raises ``sttw.ActionError`` (NaN is refused by the core)."""
    raw = np.asarray(action)
    if raw.dtype.kind not in "biuf":
        raise ActionError(f"the action {action!r} is not a number (dtype {raw.dtype})")
    a = raw.astype(np.float64)
    if a.size != 1 or a.ndim > 1:
        raise ActionError(f"the action has shape {a.shape}; it must be (1,): one steering torque in N m")
    return float(a.reshape(()))


class NarrowTerrainEnv(gym.Env):
    """The single-track two-wheeled robot on a narrow terrain.

    Args:
        terrain: a built-in name, ``"generated:SEED[:DIFFICULTY]"``, a JSON path, a dict or a ``sttw.Terrain``.
        reward: ``"r0"`` (C1 - C2, the paper's), ``"r1"`` (C1) or ``"r2"`` (1 - C2).
        scenario: ``"none"``, ``"actuator"``, ``"force"`` or ``"perception"`` (the paper's robustness tests).
        render_mode: ``None`` or ``"rgb_array"`` (a software top view, no GPU).
        render_size_px: (width, height) of the rendered image.

    ``reset(seed=S)`` seeds the scenario's noise with S, as ``sttw run --seed S``
    does, so the same seed and actions give the same trajectory as the CLI. With
    ``seed=None`` the episode's seed is drawn from ``self.np_random``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(
        self,
        terrain: TerrainLike = "training",
        reward: str = "r0",
        scenario: str = "none",
        render_mode: str | None = None,
        render_size_px: tuple[int, int] = (480, 240),
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes'] + [None]}")
        self.render_mode = render_mode
        self.render_size_px = (int(render_size_px[0]), int(render_size_px[1]))
        self._core = CoreEnv(load_terrain(terrain), reward, scenario)
        self.observation_space = observation_space()
        self.action_space = action_space()
        self.reward_kind = reward
        self.scenario = scenario
        self.episode_seed: int | None = None

    @property
    def terrain(self):
        return self._core.terrain

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is not None and not 0 <= seed < 2**64:
            raise ValueError(f"seed {seed} is not in [0, 2**64)")
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; NarrowTerrain-v0 takes none")
        super().reset(seed=seed)
        if seed is not None:
            self.episode_seed = int(seed)
        else:
            self.episode_seed = int(self.np_random.integers(0, SEED_BOUND))
        grid, state, info = self._core.reset(self.episode_seed)
        info["seed"] = self.episode_seed
        return {"grid": grid, "state": state}, info

    def step(self, action):
        grid, state, reward, terminated, truncated, info = self._core.step(torque_of(action))
        return {"grid": grid, "state": state}, reward, terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        return self._core.render_top(*self.render_size_px)
