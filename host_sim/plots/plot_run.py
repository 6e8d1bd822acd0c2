#!/usr/bin/env python3
"""Plots of one `vfsim run` output directory, like the paper's figures.

usage: /usr/bin/python3 host_sim/plots/plot_run.py DIR

Reads DIR/trace.csv and DIR/summary.json and writes
  DIR/error.png       vision error profile (Figs. 7-11, 16, 19, 20)
  DIR/trajectory.png  tool path with the printed path, tube, obstacle or target (Figs. 8, 12, 14, 18)
  DIR/profiles.png    velocity and force profiles (Figs. 11, 13, 15, 17, 21)
Only the traced runs (by default the first subject's first trial of each
condition) are drawn.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(dirname):
    runs = {}
    with open(os.path.join(dirname, "trace.csv"), newline="") as f:
        for row in csv.DictReader(f):
            key = (row["condition"], row["subject"], row["trial"])
            runs.setdefault(key, []).append(row)
    with open(os.path.join(dirname, "summary.json")) as f:
        summary = json.load(f)
    return runs, summary


def column(rows, name, scale=1.0):
    return [float(r[name]) * scale for r in rows]


def label(key, sweep):
    cond, subject, trial = key
    if cond == "-":
        return "run"
    return f"{sweep.split('.')[-1]} = {cond}"


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    runs, summary = load(d)
    if not runs:
        print("trace.csv has no rows", file=sys.stderr)
        return 1
    sweep = summary["conditions"][0]["sweep"] if summary.get("conditions") else ""
    title = summary.get("scenario", "")

    fig, ax = plt.subplots(figsize=(8, 4))
    for key, rows in runs.items():
        task = [r for r in rows if r["phase"] == "1"]
        ax.plot(column(task, "t_s"), column(task, "vision_error_px"), lw=0.8, label=label(key, sweep))
        if any(float(r["half_width_px"]) > 0 for r in task):
            ax.plot(column(task, "t_s"), column(task, "half_width_px"), "k--", lw=0.6, label="tube half-width")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("vision error (pixels)")
    ax.set_title(f"{title}: error profile")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "error.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 6))
    first = next(iter(runs.values()))
    ax.plot(column(first, "path_x_m", 1e3), column(first, "path_y_m", 1e3), color="0.6", lw=3, alpha=0.5,
            label="printed path (nearest points)")
    # A thick path: its edges, offset from the nearest points by the tracker's
    # median half-width (pixels x footprint, the footprint from the summary).
    widths = sorted(float(r["half_width_px"]) for r in first if float(r["half_width_px"]) > 0)
    if widths and summary.get("mean_error_px"):
        footprint = summary["mean_error_m"] / summary["mean_error_px"]
        half = widths[len(widths) // 2] * footprint * 1e3
        px, py = column(first, "path_x_m", 1e3), column(first, "path_y_m", 1e3)
        for side in (1, -1):
            ex, ey = [], []
            for i in range(1, len(px)):
                dx, dy = px[i] - px[i - 1], py[i] - py[i - 1]
                n = math.hypot(dx, dy)
                if n < 1e-6:
                    continue
                ex.append(px[i] - side * half * dy / n)
                ey.append(py[i] + side * half * dx / n)
            ax.plot(ex, ey, "k-", lw=0.5, label="tube edges" if side == 1 else None)
    for key, rows in runs.items():
        ax.plot(column(rows, "tip_x_m", 1e3), column(rows, "tip_y_m", 1e3), lw=0.8, label=f"tool tip, {label(key, sweep)}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{title}: trajectory")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "trajectory.png"), dpi=110)
    plt.close(fig)

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for key, rows in runs.items():
        t = column(rows, "t_s")
        speed = [math.hypot(float(r["v_x_m_s"]), float(r["v_y_m_s"])) * 1e3 for r in rows]
        force = [math.hypot(float(r["f_meas_x_N"]), float(r["f_meas_y_N"])) for r in rows]
        a1.plot(t, speed, lw=0.7, label=label(key, sweep))
        a2.plot(t, force, lw=0.7, label=label(key, sweep))
    a1.set_ylabel("speed (mm/s)")
    a2.set_ylabel("|measured force| (N)")
    a2.set_xlabel("time (s)")
    a1.set_title(f"{title}: velocity and force profiles")
    a1.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "profiles.png"), dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
