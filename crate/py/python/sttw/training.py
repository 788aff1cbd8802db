"""The trainer from Python: ``sttw.train`` runs the same session as ``sttw train``
(the Rust trainer with its native learner, no torch), into the same run folder:
``episodes.csv``, ``eval.csv``, ``config.toml``, ``checkpoint/``, ``actors/``.

    import sttw
    sttw.train("experiments/paper.toml", "runs/paper", seed=0, episodes=3000)
    sttw.train(out="runs/paper", resume=True, episodes=4000)   # go on, the run's own config

The arguments are ``sttw train``'s flags: ``config`` (``--config``), ``out``
(``--out``), ``sets`` (``--set KEY=VALUE``, a list), ``seed``, ``episodes``,
``resume``, ``threads``. Training runs with the GIL released. Ctrl-C stops it
at the end of the episode in progress with a checkpoint there, then raises
``KeyboardInterrupt``; ``resume=True`` continues exactly (docs/python.md).
"""

from __future__ import annotations

import errno
import numbers
import os
from typing import Any, Callable, Iterable, Optional, Union

from sttw import _sttw

PathLike = Union[str, "os.PathLike[str]"]


def _count(name: str, value: Any, low: int, high: Optional[int] = None) -> Optional[int]:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, not {type(value).__name__}")
    if value < low or (high is not None and value > high):
        rule = f"{low} to {high}" if high is not None else f"at least {low}"
        raise ValueError(f"{name} is {value}; it must be {rule}")
    return int(value)


def _sets(sets: Iterable[str]) -> list:
    if isinstance(sets, (str, bytes)):
        raise TypeError("sets must be a list of 'section.key=value' strings, not one string")
    out = []
    for s in sets:
        if not isinstance(s, str) or "=" not in s:
            raise ValueError(f"sets: {s!r} is not 'section.key=value' (as sttw train --set takes it)")
        out.append(s)
    return out


def train(
    config: Optional[PathLike] = None,
    out: Optional[PathLike] = None,
    *,
    seed: Optional[int] = None,
    episodes: Optional[int] = None,
    resume: bool = False,
    threads: int = 1,
    sets: Iterable[str] = (),
    on_episode: Optional[Callable[[dict], Any]] = None,
    verbose: bool = True,
) -> dict:
    """Trains the run in ``out`` as ``sttw train --config CONFIG --out OUT`` does.

    ``config``: the recipe (a TOML file, docs/training.md); with ``resume=True`` it
    may be left out, and the run's own config is used. ``seed`` and ``episodes``
    replace the recipe's ``run.seed`` and ``episodes`` (the budget, resumed
    episodes included). ``threads``: 1 or 2 (TD3's critics side by side, the same
    result). ``on_episode(info)`` is called after every episode with its row of
    ``episodes.csv`` (and ``info["eval"]`` when an evaluation ran); an exception it
    raises stops the run at that episode, checkpointed, and is raised. ``verbose``
    writes the set-up notes and the progress line every 10 episodes to
    ``sys.stderr``.

    Returns the run's state: ``episodes``, ``total_steps``, ``updates``,
    ``wall_time_s``, ``first_pass_episode``, ``avg_max_distance_m``, ...

    Raises ``FileNotFoundError`` for a missing ``config``, ``sttw.TrainConfigError``
    (a ``ValueError``) for a recipe that breaks a rule (naming ``section.key``), and
    ``sttw.RunError`` for a run folder that cannot be started or resumed.
    """
    if out is None:
        raise TypeError("train() needs out, the run folder (sttw train --out)")
    out = os.fspath(out)
    if config is not None:
        config = os.fspath(config)
        if not os.path.isfile(config):
            what = "is not a regular file" if os.path.exists(config) else "not found"
            raise FileNotFoundError(errno.ENOENT, f"training config {what}", config)
    if not isinstance(resume, bool):
        raise TypeError(f"resume must be True or False, not {type(resume).__name__}")
    if on_episode is not None and not callable(on_episode):
        raise TypeError("on_episode must be callable")
    return _sttw.train(
        out,
        config,
        sets=_sets(sets),
        seed=_count("seed", seed, 0),
        episodes=_count("episodes", episodes, 1, _sttw.MAX_EPISODES),
        resume=resume,
        threads=_count("threads", threads, 1, _sttw.MAX_THREADS),
        on_episode=on_episode,
        verbose=bool(verbose),
    )


def episodes_done(out: PathLike) -> int:
    """Episodes the run in ``out`` has finished as of its checkpoint (0: none yet)."""
    return _sttw.episodes_done(os.fspath(out))
