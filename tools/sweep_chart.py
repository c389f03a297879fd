#!/usr/bin/python3
"""Draws `cellproj sweep`'s chart: frame time (ms, log) against mean error
(log) against the linear truth, one labelled marker per combination, the
Pareto front (no other row both faster and more accurate) drawn as a step
line. usage: sweep_chart.py SWEEP.json CHART.png"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"average": "#1f77b4", "pixel-exp": "#ff7f0e", "thick-exact": "#2ca02c",
           "preintegrated": "#9467bd", "pixel-exact": "#d62728", "auto": "#17becf"}
MARKERS = {"none": "o", "problem": "s", "faces": "D", "tets": "^"}


def pareto(rows):
    """Rows on the front: sorted by time, each more accurate than all faster."""
    front, best = [], float("inf")
    for row in sorted(rows, key=lambda r: (r["ms"], r["error"])):
        if row["error"] < best:
            front.append(row)
            best = row["error"]
    return front


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        sweep = json.load(f)
    floor_error = 1e-9  # an exact row (error 0) still has a place on a log axis
    rows = [{"label": r["label"], "ms": r["total_ms"], "error": max(r["error"]["linear"]["mean"], floor_error),
             "color": r["color"], "subdivide": r["subdivide"]} for r in sweep["rows"]]
    for peer in sweep.get("peers", []):
        rows.append({"label": peer["label"], "ms": peer["total_ms"],
                     "error": max(peer["error"]["linear"]["mean"], floor_error), "color": "peer", "subdivide": "peer"})
    fig, ax = plt.subplots(figsize=(12, 8))
    front = pareto(rows)
    on_front = {id(r) for r in front}
    for r in rows:
        ax.scatter(r["ms"], r["error"], c=COLOURS.get(r["color"], "black"), marker=MARKERS.get(r["subdivide"], "*"),
                   s=36, zorder=3)
        # Every marker labelled; the front's larger, in bold, the others small and grey.
        if id(r) in on_front:
            ax.annotate(r["label"], (r["ms"], r["error"]), fontsize=7, weight="bold", xytext=(4, 3),
                        textcoords="offset points", zorder=4)
        else:
            ax.annotate(r["label"], (r["ms"], r["error"]), fontsize=4.5, color="#555555", xytext=(3, -6),
                        textcoords="offset points", rotation=-20)
    ax.step([r["ms"] for r in front], [r["error"] for r in front], where="post", color="black", lw=1, zorder=2,
            label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("frame ms (median, %s)" % sweep.get("device", ""))
    ax.set_ylabel("mean absolute error against the linear truth")
    ax.set_title("%s, %dx%d: speed against accuracy" % (sweep["scene"], sweep["width"], sweep["height"]))
    for name, colour in COLOURS.items():
        ax.scatter([], [], c=colour, label=name)
    for name, marker in MARKERS.items():
        ax.scatter([], [], c="grey", marker=marker, label="subdivide " + name)
    if sweep.get("peers"):
        ax.scatter([], [], c="black", marker="*", label="VTK (sweep --peers), scored over RGB")
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=130)


if __name__ == "__main__":
    main()
