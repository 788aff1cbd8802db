#!/usr/bin/env python3
"""Ranks exported checkpoints (ONNX actors) on validation terrains only.

Rule (the one used for every committed model since episode 3950):
1. `val`: deterministic passes over the validation terrains (no noise),
   ties broken by the total distance reached;
2. `robust`, for the `--top` best by `val`: passes over no noise plus
   `--noisy-runs` seeded runs each of scenarios I (actuator) and II (force)
   on the same terrains; the pick is the best by robust, then val.
The five built-in terrains are evaluated for the record only ("tests"),
never used for the ranking.

Usage: scripts/select_checkpoint.py --val runs/val/kept.txt,runs/val2/kept.txt
           [--top 14] [--noisy-runs 2] [--cache FILE] ONNX...
(each kept.txt lists one terrain file per line). Prints one line per
checkpoint, best last, and the pick.
"""
import argparse
import json
import os
import subprocess
import sys

BIN = os.path.join(os.path.dirname(__file__), "..", "target", "release", "sttw")
TESTS = ["training", "test1", "test2", "test3", "test4"]


def evaluate(policy, terrains, scenario="none", runs=1):
    out = subprocess.run(
        [BIN, "eval", "--policy", policy, "--terrain", ",".join(terrains), "--scenario", scenario, "--runs", str(runs), "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    return json.loads(out)["runs"]


def read_lists(spec):
    """The terrain files listed in the comma-separated list files `spec`
    (one path per line), in order."""
    terrains = []
    for f in spec.split(","):
        terrains += [l.strip() for l in open(f) if l.strip()]
    return terrains


def cache_key(kind, policy, terrain_key):
    """The --cache key of one policy's runs of `kind` on a terrain set."""
    return f"{kind}|{os.path.abspath(policy)}|{terrain_key}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--val", required=True, help="comma-separated files listing validation terrains")
    ap.add_argument("--top", type=int, default=14)
    ap.add_argument("--noisy-runs", type=int, default=2)
    ap.add_argument("--cache", help="JSON file caching results per checkpoint and terrain set")
    ap.add_argument("policies", nargs="+")
    a = ap.parse_args()
    terrains = read_lists(a.val)
    key_set = ",".join(terrains)
    cache = json.load(open(a.cache)) if a.cache and os.path.exists(a.cache) else {}

    def cached(kind, policy, fn, terrain_key=key_set):
        k = cache_key(kind, policy, terrain_key)
        if k not in cache:
            cache[k] = fn()
            if a.cache:
                # Atomic, so a killed run leaves the cache it had.
                tmp = a.cache + ".tmp"
                with open(tmp, "w") as f:
                    json.dump(cache, f)
                os.replace(tmp, a.cache)
        return cache[k]

    rows = []
    for p in a.policies:
        det = cached("val", p, lambda: evaluate(p, terrains))
        tests = cached("tests", p, lambda: evaluate(p, TESTS), ",".join(TESTS))
        rows.append({
            "policy": p,
            "val": sum(r["completed"] for r in det),
            "val_dist": sum(r["distance_m"] for r in det),
            "tests": " ".join(f"{r['terrain']}:{'OK' if r['completed'] else round(r['distance_m'])}" for r in tests),
            "tests_passed": sum(r["completed"] for r in tests),
            "det": det,
        })
    rows.sort(key=lambda r: (r["val"], r["val_dist"]))
    for r in rows[max(0, len(rows) - a.top):]:
        noisy = []
        for s in ["actuator", "force"]:
            noisy += cached(f"robust-{s}-{a.noisy_runs}", r["policy"], lambda: evaluate(r["policy"], terrains, s, a.noisy_runs))
        runs = r["det"] + noisy
        r["robust"] = sum(x["completed"] for x in runs)
        r["robust_n"] = len(runs)
    n = len(terrains)
    for r in rows:
        rob = f" | robust {r['robust']}/{r['robust_n']}" if "robust" in r else ""
        print(f"{r['policy']} | val {r['val']}/{n} {r['val_dist']:.0f} m{rob} | tests {r['tests_passed']} {r['tests']}")
    ranked = [r for r in rows if "robust" in r]
    if ranked:
        best = max(ranked, key=lambda r: (r["robust"], r["val"], r["val_dist"]))
        print(f"pick: {best['policy']} (robust {best['robust']}/{best['robust_n']}, val {best['val']}/{n})")


if __name__ == "__main__":
    sys.exit(main())
