#!/usr/bin/env python3
"""Where a policy fails on validation runways: its deterministic (no noise)
runs broken down by how they ended, by difficulty, and by two features of the
runway (a skewed platform; a gate), so a new generator feature or a training
change can be judged on the runways it concerns, not only on the total.

Reads the runs from select_checkpoint.py's --cache when they are there (same
key), and runs `sttw eval` otherwise (without writing the cache).

Usage: scripts/validation_breakdown.py --val runs/val13/kept.txt,runs/val14/kept.txt
           [--cache FILE] [--bins 0.3,0.5,0.7,0.91] ONNX...
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
from select_checkpoint import cache_key, evaluate, read_lists  # noqa: E402


GATE_REACH_M = 3.0


def features(path):
    """(name, difficulty, has a skewed platform, has a gate, the gates' x
    extents) of one generated runway."""
    t = json.load(open(path))
    difficulty = float(t["name"].rsplit("-", 1)[1])
    # A skewed platform's long edges slant: its corners have more than two y values.
    skewed = any(
        len({round(v[1], 6) for v in p["polygon_m"]}) > 2 for p in t["pieces"] if p["kind"] == "platform"
    )
    sections = t["notes"].split("Sections:", 1)[-1]
    # Obstacles' x extents; a gate's two posts share one.
    spans = [(round(min(v[0] for v in o["polygon_m"]), 3), round(max(v[0] for v in o["polygon_m"]), 3)) for o in t["obstacles"]]
    gates = sorted({s for s in spans if spans.count(s) > 1})
    return t["name"], difficulty, skewed, "gate" in sections, gates


def share(runs):
    return f"{sum(r['completed'] for r in runs)}/{len(runs)}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--val", required=True, help="comma-separated files listing validation terrains")
    ap.add_argument("--cache", help="select_checkpoint.py's cache, read only")
    ap.add_argument("--bins", default="0.3,0.5,0.7,0.91", help="difficulty bin edges")
    ap.add_argument("policies", nargs="+")
    a = ap.parse_args()
    terrains = read_lists(a.val)
    feat = {f[0]: f[1:] for f in map(features, terrains)}
    edges = [float(x) for x in a.bins.split(",")]
    cache = json.load(open(a.cache)) if a.cache and os.path.exists(a.cache) else {}
    n_skew = sum(f[1] for f in feat.values())
    n_gate = sum(f[2] for f in feat.values())
    print(f"{len(terrains)} runways: {n_skew} with a skewed platform, {n_gate} with a gate")
    for p in a.policies:
        key = cache_key("val", p, ",".join(terrains))
        runs = cache[key] if key in cache else evaluate(p, terrains)
        ends = {}
        for r in runs:
            if not r["completed"]:
                end = r["termination"]
                # The robot's x is its rear contact: a collision up to GATE_REACH_M
                # before a gate's posts is a collision with that gate.
                if end == "collided" and any(lo - GATE_REACH_M <= r["distance_m"] <= hi for lo, hi in feat[r["terrain"]][3]):
                    end = "collided with a gate"
                ends[end] = ends.get(end, 0) + 1
        print(f"{p}: passed {share(runs)}; failures " + ", ".join(f"{k} {v}" for k, v in sorted(ends.items())))
        for lo, hi in zip(edges, edges[1:]):
            b = [r for r in runs if lo <= feat[r["terrain"]][0] < hi]
            sk = [r for r in b if feat[r["terrain"]][1]]
            no = [r for r in b if not feat[r["terrain"]][1]]
            ga = [r for r in b if feat[r["terrain"]][2]]
            ng = [r for r in b if not feat[r["terrain"]][2]]
            print(
                f"  difficulty [{lo}, {hi}): {share(b)}; skewed platform {share(sk)}, none {share(no)};"
                f" gate {share(ga)}, none {share(ng)}"
            )


if __name__ == "__main__":
    sys.exit(main())
