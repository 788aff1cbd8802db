"""sttw: a single-track two-wheeled robot on narrow elevated runways.

The environment of the Rust project sttw (the paper's: a 211 kg robot at 25 km/h
on 1 m runways, seeing a 41 x 41 passability grid) for Gymnasium. ``import sttw``
registers ``sttw/NarrowTerrain-v0``:

    import gymnasium as gym, sttw
    env = gym.make("sttw/NarrowTerrain-v0", terrain="training")
    envs = gym.make_vec("sttw/NarrowTerrain-v0", num_envs=8, vectorization_mode="vector_entry_point")

    sttw.evaluate("models/td3_actor.onnx", ["test1"], runs=5, scenario="force")
    sttw.eval_suite("suites/validation", policy="models/td3_actor.onnx")
    sttw.train("experiments/paper.toml", "runs/paper", seed=0)   # = sttw train

``python -m sttw.study`` runs the paper's studies on Ray Tune (Ray optional).

docs/python.md has the spaces, the ONNX contract, evaluation and the benchmark.
"""

import gymnasium as _gym

from sttw._sttw import (
    BUILTIN_TERRAINS,
    CONTROLLERS,
    GRID_COLS,
    GRID_ROWS,
    MAX_STEER_TORQUE_NM,
    REWARDS,
    SCENARIOS,
    STATE_NAMES,
    ActionError,
    EnvConfigError,
    EpisodeOverError,
    PolicyError,
    RunError,
    SuiteError,
    Terrain,
    TrainConfigError,
    TerrainError,
    __version__,
)
from sttw.policy import OnnxPolicy
from sttw.terrain import load_terrain, load_policy
from sttw.env import NarrowTerrainEnv
from sttw.evaluation import PAPER_TERRAINS, eval_suite, evaluate
from sttw.training import episodes_done, train

ENV_ID = "sttw/NarrowTerrain-v0"

# Gymnasium 1.x dropped plugin entry points ("gymnasium.envs"), so registering
# is done here, at import: `import sttw` (or the id "sttw:sttw/NarrowTerrain-v0",
# which makes gym.make import it) is all it takes.
if ENV_ID not in _gym.registry:
    _gym.register(
        id=ENV_ID,
        entry_point="sttw.env:NarrowTerrainEnv",
        vector_entry_point="sttw.vector:NarrowTerrainVectorEnv",
    )

__all__ = [
    "ENV_ID",
    "NarrowTerrainEnv",
    "Terrain",
    "OnnxPolicy",
    "load_terrain",
    "load_policy",
    "evaluate",
    "eval_suite",
    "train",
    "episodes_done",
    "TrainConfigError",
    "RunError",
    "PAPER_TERRAINS",
    "CONTROLLERS",
    "SuiteError",
    "TerrainError",
    "ActionError",
    "EnvConfigError",
    "EpisodeOverError",
    "PolicyError",
    "BUILTIN_TERRAINS",
    "REWARDS",
    "SCENARIOS",
    "STATE_NAMES",
    "GRID_ROWS",
    "GRID_COLS",
    "MAX_STEER_TORQUE_NM",
    "__version__",
]
