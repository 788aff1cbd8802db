"""Terrains and policies from what a Python caller has: a built-in name, a file,
a dict, or a seeded generator. The files are read here, bounded; the Rust core
validates the content (its errors name the field and the rule)."""

from __future__ import annotations

import json
import os
from typing import Any, Union

from sttw._sttw import BUILTIN_TERRAINS, PolicyError, Terrain, TerrainError
from sttw.policy import OnnxPolicy

# Larger than any terrain the core accepts (its own limit, TerrainLimits, is
# checked on the text) and than any actor ONNX (the guard's file-size limit):
# a bound on what is read, not the rule.
MAX_FILE_BYTES = 64 * 1024 * 1024

TerrainLike = Union[str, "os.PathLike[str]", dict, Terrain]


def _read_bounded(path: "str | os.PathLike[str]", what: str, error: type, limit: int = MAX_FILE_BYTES) -> bytes:
    try:
        if not os.path.isfile(path):
            raise error(f"{what} {os.fspath(path)!r} is not a regular file")
        with open(path, "rb") as f:
            data = f.read(limit + 1)
    except OSError as e:
        raise error(f"reading {what} {os.fspath(path)!r}: {e}") from e
    if len(data) > limit:
        raise error(f"{what} {os.fspath(path)!r} is over {limit} bytes")
    return data


def load_terrain(terrain: TerrainLike) -> Terrain:
    """A validated terrain from:

    - a built-in name (``sttw.BUILTIN_TERRAINS``: training, straight, test1 ... test4);
    - ``"generated:SEED"`` or ``"generated:SEED:DIFFICULTY"`` (the seeded generator,
      difficulty in [0, 1], default 0.5);
    - a path to a terrain JSON file (docs/terrain-format.md);
    - a dict of that JSON;
    - a ``sttw.Terrain``.

    Raises ``sttw.TerrainError`` naming the problem.
    """
    if isinstance(terrain, Terrain):
        return terrain
    if isinstance(terrain, dict):
        try:
            text = json.dumps(terrain, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise TerrainError(f"the terrain dict is not JSON: {e}") from e
        return Terrain.from_json(text)
    if isinstance(terrain, str) and terrain in BUILTIN_TERRAINS:
        return Terrain.builtin(terrain)
    if isinstance(terrain, str) and terrain.startswith("generated:"):
        parts = terrain.split(":")
        try:
            seed = int(parts[1])
            difficulty = float(parts[2]) if len(parts) > 2 else 0.5
            if len(parts) > 3 or seed < 0:
                raise ValueError
        except (ValueError, IndexError):
            raise TerrainError(
                f"{terrain!r}: a generated terrain is 'generated:SEED' or 'generated:SEED:DIFFICULTY' "
                "(SEED a non-negative integer, DIFFICULTY in [0, 1])"
            ) from None
        return Terrain.generate(seed, difficulty)
    if isinstance(terrain, (str, os.PathLike)):
        if isinstance(terrain, str) and not os.path.exists(terrain):
            raise TerrainError(
                f"{terrain!r} is neither a built-in terrain ({', '.join(BUILTIN_TERRAINS)}), "
                "nor 'generated:SEED[:DIFFICULTY]', nor an existing file"
            )
        data = _read_bounded(terrain, "the terrain file", TerrainError)
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as e:
            raise TerrainError(f"the terrain file {os.fspath(terrain)!r} is not UTF-8: {e}") from e
        return Terrain.from_json(text)
    raise TerrainError(
        f"a terrain is a built-in name, 'generated:SEED', a path, a dict or a sttw.Terrain, not {type(terrain).__name__}"
    )


def load_policy(path: "str | os.PathLike[str]") -> OnnxPolicy:
    """An exported actor (ONNX) loaded by the same loader as ``sttw eval`` and the
    playground; raises ``sttw.PolicyError`` naming what does not fit the contract.
    It speaks Stable-Baselines3's ``predict`` (``sttw.OnnxPolicy``)."""
    policy = OnnxPolicy(_read_bounded(path, "the policy file", PolicyError))
    policy.source = os.fspath(path)
    return policy


def terrain_list(terrain: Any, num_envs: int) -> list[Terrain]:
    """One terrain per sub-env: a list of ``num_envs`` terrains, ``"generated"``
    (the generator's seeds 0 ... num_envs-1, difficulty 0.5), ``"generated:SEED"``
    (seeds SEED ... SEED+num_envs-1), or one terrain for all."""
    if isinstance(terrain, (list, tuple)):
        if len(terrain) != num_envs:
            raise TerrainError(f"the terrain list has {len(terrain)} entries; num_envs is {num_envs}")
        return [load_terrain(t) for t in terrain]
    if isinstance(terrain, str) and (terrain == "generated" or terrain.startswith("generated:")):
        parts = terrain.split(":")
        base = parts[1] if len(parts) > 1 else "0"
        rest = ":" + parts[2] if len(parts) > 2 else ""
        if len(parts) > 3 or not base.isdigit():
            raise TerrainError(f"{terrain!r}: expected 'generated', 'generated:SEED' or 'generated:SEED:DIFFICULTY'")
        return [load_terrain(f"generated:{int(base) + i}{rest}") for i in range(num_envs)]
    one = load_terrain(terrain)
    return [one] * num_envs
