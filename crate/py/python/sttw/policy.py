"""``sttw.OnnxPolicy``: an exported actor (ONNX) loaded by the core's loader, the
one ``sttw eval`` and the playground use, that speaks Stable-Baselines3's
``predict``, so ``stable_baselines3.common.evaluation.evaluate_policy(policy, venv)``
and other code written for SB3 models drive it."""

from __future__ import annotations

from typing import Any

import numpy as np

from sttw._sttw import GRID_COLS, GRID_ROWS, STATE_NAMES, ActionError
from sttw._sttw import OnnxPolicy as _NativePolicy

GRID_LEN = GRID_ROWS * GRID_COLS


class OnnxPolicy(_NativePolicy):
    """An exported actor: ``OnnxPolicy(onnx_bytes)``, or ``sttw.load_policy(path)``.

    - ``torque_nm(grid, state)``: the steering torque, N m, for one raw observation.
    - ``predict(obs, state=None, episode_start=None, deterministic=True)``: SB3's
      interface, on one observation of ``NarrowTerrainEnv`` (a dict with ``grid``
      (41, 41) and ``state`` (10,)) or a batch of the vector envs
      (``NarrowTerrainVectorEnv``, or an SB3 ``VecEnv``: ``grid`` (n, 41, 41), ``state``
      (n, 10)). It returns ``(actions, None)``: actions in the env's action space, the
      steering torque in N m, shape (1,) for one observation and (n, 1) for a batch.
      The actor is deterministic and has no recurrent state (``state`` and
      ``episode_start`` are accepted and not used; ``deterministic=False`` gives the
      same actions).

    ``source`` is the path it was loaded from (``None`` for bytes).
    """

    source: "str | None" = None

    def predict(
        self,
        observation: dict[str, Any],
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        try:
            grid = np.asarray(observation["grid"], dtype=np.float32)
            s_b = np.asarray(observation["state"], dtype=np.float32)
        except (KeyError, TypeError, IndexError) as e:
            raise ActionError(
                f"predict takes the env's observation, a dict with 'grid' and 'state' (not {type(observation).__name__})"
            ) from e
        except ValueError as e:
            raise ActionError(f"the observation is not numbers: {e}") from e
        single = s_b.ndim == 1
        n_state = len(STATE_NAMES)
        if single and s_b.shape == (n_state,) and grid.size == GRID_LEN:
            grids, states = grid.reshape(1, GRID_LEN), s_b.reshape(1, n_state)
        elif s_b.ndim == 2 and s_b.shape[1] == n_state and grid.size == s_b.shape[0] * GRID_LEN:
            grids, states = grid.reshape(s_b.shape[0], GRID_LEN), s_b
        else:
            raise ActionError(
                f"the observation has grid {grid.shape} and state {s_b.shape}: one observation is "
                f"({GRID_ROWS}, {GRID_COLS}) and ({n_state},), a batch (n, {GRID_ROWS}, {GRID_COLS}) and (n, {n_state})"
            )
        torques = self.torque_nm_batch(np.ascontiguousarray(grids), np.ascontiguousarray(states))
        actions = torques.reshape(-1, 1)
        return (actions[0] if single else actions), None

    def __call__(self, observation: dict[str, Any]) -> np.ndarray:
        """``predict(observation)[0]``."""
        return self.predict(observation)[0]
