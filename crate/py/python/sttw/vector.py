"""``sttw.vector.NarrowTerrainVectorEnv``: N environments stepped in Rust in one
call, across threads with the GIL released, written into NumPy arrays allocated
once. Autoreset is Gymnasium's default, ``AutoresetMode.NEXT_STEP``.

Seeds follow ``gymnasium.vector.SyncVectorEnv`` of ``NarrowTerrainEnv``s exactly
(``reset(seed=S)`` seeds env i with S + i; an autoreset draws the episode seed
from env i's own ``np_random``), so the two give the same numbers.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from sttw._sttw import GRID_COLS, GRID_ROWS, STATE_NAMES, ActionError, CoreVectorEnv, EnvConfigError
from sttw.env import SEED_BOUND, action_space, observation_space
from sttw.terrain import terrain_list


class NarrowTerrainVectorEnv(VectorEnv):
    """``num_envs`` narrow-terrain environments.

    Args:
        num_envs: how many.
        terrain: one terrain for all (a name, path, dict or ``sttw.Terrain``), a list of
            ``num_envs`` of them, or ``"generated[:SEED[:DIFFICULTY]]"`` for the seeded
            generator's terrains SEED ... SEED + num_envs - 1.
        reward, scenario: as ``NarrowTerrainEnv``.
        num_threads: worker threads (default: the cores, at most ``num_envs``; 1 steps on
            the calling thread).
        copy: return copies of the observation arrays (Gymnasium's default); with
            ``False`` the arrays returned are the ones the next step overwrites.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        terrain: Any = "training",
        reward: str = "r0",
        scenario: str = "none",
        num_threads: int | None = None,
        copy: bool = True,
        render_mode: str | None = None,
        **kwargs: Any,
    ):
        if kwargs:
            raise EnvConfigError(f"unknown arguments {sorted(kwargs)}")
        if render_mode is not None:
            raise EnvConfigError("the vector env does not render; make single envs for rgb_array")
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise EnvConfigError(f"num_envs is {num_envs!r}; it must be a positive integer")
        self.num_envs = int(num_envs)
        self._core = CoreVectorEnv(terrain_list(terrain, self.num_envs), reward, scenario, num_threads)
        self.copy = copy
        self.render_mode = None
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        self._grid = np.zeros((n, GRID_ROWS, GRID_COLS), np.float32)
        self._state = np.zeros((n, len(STATE_NAMES)), np.float32)
        self._reward = np.zeros(n, np.float64)
        self._terminated = np.zeros(n, np.bool_)
        self._truncated = np.zeros(n, np.bool_)
        self._info = np.zeros((n, len(self._core.info_columns)), np.float64)
        self._seeds = np.zeros(n, np.uint64)
        self._autoreset = np.zeros(n, np.bool_)
        self._env_rngs: list[np.random.Generator | None] = [None] * n
        self._actions = np.zeros(n, np.float64)
        self._all = np.ones(n, np.bool_)
        self._every = np.ones(n, np.bool_)
        self._every.flags.writeable = False

    @property
    def num_threads(self) -> int:
        return self._core.num_threads

    def _draw_seed(self, i: int) -> int:
        if self._env_rngs[i] is None:
            self._env_rngs[i], _ = seeding.np_random(None)
        return int(self._env_rngs[i].integers(0, SEED_BOUND))

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        n = self.num_envs
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if options:
            raise ValueError(f"unknown reset options {sorted(options)}; NarrowTerrain-v0 takes only reset_mask")
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                raise ValueError(f"options['reset_mask'] must be a bool array of shape ({n},) with a True; got {mask!r}")
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"{len(seeds)} seeds for {n} envs")
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0] if isinstance(seeds[0], int) else None)
        for i, s in enumerate(seeds):
            if mask is not None and not mask[i]:
                continue
            if s is not None:
                if not 0 <= s < 2**64:
                    raise ValueError(f"seed {s} is not in [0, 2**64)")
                self._env_rngs[i], _ = seeding.np_random(int(s))
                self._seeds[i] = s
            else:
                self._seeds[i] = self._draw_seed(i)
        self._core.reset(self._seeds, self._grid, self._state, self._info, mask)
        reset = self._all if mask is None else mask
        self._autoreset[reset] = False
        self._terminated[reset] = False
        self._truncated[reset] = False
        info = self._infos([])
        info["seed"] = self._seeds.copy()
        return self._obs(), info

    def step(self, actions):
        try:
            a = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ActionError(f"the actions are not numbers: {e}") from None
        if a.shape not in ((self.num_envs, 1), (self.num_envs,)):
            raise ActionError(f"the actions have shape {a.shape}; they must be ({self.num_envs}, 1): one torque (N m) per env")
        self._actions[:] = a.reshape(self.num_envs)
        for i in np.flatnonzero(self._autoreset):
            self._seeds[i] = self._draw_seed(int(i))
        ended = self._core.step(
            self._actions, self._seeds, self._grid, self._state, self._reward, self._terminated, self._truncated, self._info
        )
        np.logical_or(self._terminated, self._truncated, out=self._autoreset)
        rewards, terminated, truncated = (
            (self._reward.copy(), self._terminated.copy(), self._truncated.copy())
            if self.copy
            else (self._reward, self._terminated, self._truncated)
        )
        return self._obs(), rewards, terminated, truncated, self._infos(ended)

    def _obs(self) -> dict[str, np.ndarray]:
        if self.copy:
            return {"grid": self._grid.copy(), "state": self._state.copy()}
        return {"grid": self._grid, "state": self._state}

    def _infos(self, ended: list[tuple[int, str]]) -> dict[str, Any]:
        """Gymnasium's vector info: each key an array over the envs, ``_key`` its mask
        (one read-only all-true mask shared by the columns every env has)."""
        columns = self._info.T.copy()
        info: dict[str, Any] = {}
        for j, name in enumerate(self._core.info_columns):
            info[name] = columns[j]
            info["_" + name] = self._every
        termination = np.full(self.num_envs, None, dtype=object)
        mask = np.zeros(self.num_envs, np.bool_)
        for i, end in ended:
            termination[i] = end
            mask[i] = True
        info["termination"] = termination
        info["_termination"] = mask
        return info

    def close_extras(self, **kwargs: Any):
        self._core = None
