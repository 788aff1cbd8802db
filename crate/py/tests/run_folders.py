"""Run folders compared file by file, without their clocks: the trainer is
deterministic, so two runs of one recipe and seed differ only in wall times."""

import json
import pathlib

# The keys of state.json and of the snapshots' JSON that are clocks.
CLOCK_KEYS = {"wall_time_s", "first_pass_wall_time_s", "update_wall_s", "learner_update_wall_s"}


def _without_clocks(path: pathlib.Path) -> bytes:
    data = path.read_bytes()
    if path.suffix == ".json":
        value = json.loads(data)
        if isinstance(value, dict):
            for k in CLOCK_KEYS:
                value.pop(k, None)
        return json.dumps(value, sort_keys=True).encode()
    if path.suffix == ".csv":
        lines = data.decode().splitlines()
        header = lines[0].split(",") if lines else []
        wall = header.index("wall_time_s") if "wall_time_s" in header else None
        kept = [",".join(c for i, c in enumerate(line.split(",")) if i != wall) for line in lines]
        return "\n".join(kept).encode()
    return data


def run_files(run: pathlib.Path) -> dict:
    """Every file under ``run`` by relative path, its clocks dropped."""
    return {str(p.relative_to(run)): _without_clocks(p) for p in sorted(run.rglob("*")) if p.is_file()}


def assert_same_run(a: pathlib.Path, b: pathlib.Path) -> None:
    fa, fb = run_files(a), run_files(b)
    assert sorted(fa) == sorted(fb), f"{a} and {b} hold different files"
    for name in fa:
        assert fa[name] == fb[name], f"{name} differs between {a} and {b}"
