"""``sttw.evaluate`` and ``sttw.eval_suite``: a controller on terrains x seeds, or
on a split of the frozen benchmark (``suites/``), by the core's one evaluation
path, the same as ``sttw eval``: the same runways and seeds give the same
numbers, and the dicts have the fields of ``sttw eval --json`` (with and without
``--suite``). The runs go in Rust with the GIL released.

    import sttw
    sttw.evaluate("models/td3_actor.onnx", ["test1", "test2"], runs=5, scenario="actuator")
    sttw.eval_suite("suites/validation", policy="models/td3_actor.onnx")["groups"][0]["all"]
    sttw.eval_suite("suites/paper", controller="ryou")
"""

from __future__ import annotations

import json
import os
from typing import Any, Iterable, Union

from sttw import _sttw
from sttw._sttw import CONTROLLERS, MAX_RUNWAY_BYTES, MAX_SUITE_INDEX_BYTES, SUITE_INDEX_FILE, PolicyError, SuiteError
from sttw.policy import OnnxPolicy
from sttw.terrain import TerrainLike, _read_bounded, load_policy, load_terrain

# `sttw eval`'s default --terrain: the paper's five terrains.
PAPER_TERRAINS = ("training", "test1", "test2", "test3", "test4")

PolicyOrController = Union[str, "os.PathLike[str]", OnnxPolicy]


def _driver(policy_or_controller: PolicyOrController) -> tuple[str, "OnnxPolicy | None"]:
    """A registry name and the actor for it: an ``OnnxPolicy``, a path to an ONNX
    file (``td3``), or a controller name (``sttw.CONTROLLERS``)."""
    if isinstance(policy_or_controller, OnnxPolicy):
        return "td3", policy_or_controller
    if isinstance(policy_or_controller, str) and policy_or_controller in CONTROLLERS:
        return policy_or_controller, None
    if isinstance(policy_or_controller, (str, os.PathLike)):
        return "td3", load_policy(policy_or_controller)
    raise PolicyError(
        "drive with an sttw.OnnxPolicy, a path to an exported actor (.onnx) or a controller name "
        f"({', '.join(CONTROLLERS)}), not {type(policy_or_controller).__name__}"
    )


def evaluate(
    policy_or_controller: PolicyOrController,
    terrains: "Iterable[TerrainLike]" = PAPER_TERRAINS,
    runs: int = 1,
    seed: int = 0,
    scenario: str = "none",
) -> dict[str, Any]:
    """Drives ``policy_or_controller`` (an ``OnnxPolicy``, a path to an ONNX actor, or a
    controller name such as ``"ryou"``) on each terrain (anything ``sttw.load_terrain``
    takes), ``runs`` runs each with seeds ``seed`` ... ``seed + runs - 1``, under
    ``scenario`` (``"none"``, ``"actuator"``, ``"force"``, ``"perception"``).

    Returns what ``sttw eval --json`` prints: ``{"runs": [{"terrain", "scenario", "seed",
    "completed", "termination", "distance_m", "sim_time_s", "wall_time_s"}, ...]}``,
    terrain by terrain, seed by seed.
    """
    controller, policy = _driver(policy_or_controller)
    loaded = [load_terrain(t) for t in terrains]
    text = _sttw.evaluate_terrains(controller, policy, loaded, scenario, int(seed), int(runs))
    return json.loads(text)


def eval_suite(
    suite: "str | os.PathLike[str]",
    policy: "str | os.PathLike[str] | OnnxPolicy | None" = None,
    controller: str = "td3",
    scenario: str = "none",
    runs: int = 1,
    seed: int = 0,
    threads: "int | None" = None,
) -> dict[str, Any]:
    """Drives ``controller`` (``td3`` with ``policy``: a path or an ``OnnxPolicy``; or a
    baseline: ``ryou``, ``rrt``, ``apf``, ``pid``) on every runway of the split in the
    directory ``suite`` (``suites/validation``, ``suites/test``, ``suites/paper``), ``runs``
    runs each from ``seed``, under ``scenario``, on ``threads`` threads (default: every
    core; the results do not depend on it).

    Returns what ``sttw eval --suite DIR --json`` prints: ``suite``, ``split``,
    ``controller``, ``policy``, ``scenario``, ``runs_per_runway``, ``seed``, ``groups``
    (pass rates with 95% Wilson intervals: all, and by difficulty) and every run.
    Raises ``sttw.SuiteError`` for a malformed split, naming the file.
    """
    label = None
    actor = None
    if controller == "td3" and policy is not None:
        actor = policy if isinstance(policy, OnnxPolicy) else load_policy(policy)
        label = actor.source if isinstance(policy, OnnxPolicy) else os.fspath(policy)
    elif policy is not None:
        raise PolicyError(f"policy=: the {controller} controller takes no actor (only td3 does)")
    index_path = os.path.join(os.fspath(suite), SUITE_INDEX_FILE)
    index_text = _read_text(index_path, "the suite index", MAX_SUITE_INDEX_BYTES)
    files = _sttw.suite_runway_files(index_text, index_path)
    paths = [os.path.join(os.fspath(suite), f) for f in files]
    texts = [_read_text(p, "the runway file", MAX_RUNWAY_BYTES) for p in paths]
    threads = threads if threads is not None else (os.cpu_count() or 1)
    text = _sttw.evaluate_suite_texts(
        index_text, index_path, texts, paths, os.fspath(suite), controller, actor, label, scenario, int(seed), int(runs),
        max(1, int(threads)),
    )
    return json.loads(text)


def _read_text(path: str, what: str, limit: int) -> str:
    data = _read_bounded(path, what, SuiteError, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SuiteError(f"{path}: not UTF-8 text: {e}") from e
