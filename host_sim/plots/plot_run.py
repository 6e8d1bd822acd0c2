#!/usr/bin/env python3
"""Plots of one `vfsim run` output directory, like the paper's figures.

usage: /usr/bin/python3 host_sim/plots/plot_run.py DIR

Reads DIR/trace.csv and DIR/summary.json and writes
  DIR/error.png       vision error profile, one panel per condition (Figs. 7-11, 16, 19, 20)
  DIR/trajectory.png  tool path over the printed path, with the tube, cone,
                      obstacle, target and switching sphere drawn as regions,
                      start and end marked, and the points where the fixture
                      switched mode (Figs. 8, 12, 14, 18)
  DIR/profiles.png    speed and force profiles, one row per condition (Figs. 11, 13, 15, 17, 21)
Only the traced runs (by default the first subject's first trial of each
condition) are drawn. A long run is drawn as its envelope (the minimum and
maximum over short windows, shaded) with the window means as a line, so that
80 s at 1 kHz stays readable.
"""
import csv
import math
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon  # noqa: E402

FLOAT_COLUMNS = ("t_s", "tip_x_m", "tip_y_m", "f_meas_x_N", "f_meas_y_N", "v_x_m_s", "v_y_m_s",
                 "vision_error_px", "path_x_m", "path_y_m", "half_width_px")
# Above this many samples a profile is drawn as its envelope.
ENVELOPE_ABOVE = 2000
ENVELOPE_WINDOWS = 800


def load(dirname):
    runs = {}
    with open(os.path.join(dirname, "trace.csv"), newline="") as f:
        for row in csv.DictReader(f):
            key = (row["condition"], row["subject"], row["trial"])
            runs.setdefault(key, []).append(row)
    out = {}
    for key, rows in runs.items():
        task = [r for r in rows if r["phase"] == "task"]
        run = {c: np.array([float(r[c]) for r in task]) for c in FLOAT_COLUMNS}
        run["mode"] = [r["mode"] for r in task]
        out[key] = run
    with open(os.path.join(dirname, "summary.json")) as f:
        summary = json.load(f)
    return out, summary


def names_of(summary):
    """The conditions' names ("c_tau = 0.3", "velocity") by their trace label."""
    names = {}
    for c in summary.get("conditions", []):
        names[c["condition"] if c["condition"] else "-"] = c.get("name", c["condition"])
    return names


def label(key, names):
    cond, subject, trial = key
    name = names.get(cond, cond)
    return name if (subject, trial) == ("0", "0") else f"{name}, subject {subject} trial {trial}"


def envelope(t, y):
    """(t, mean, low, high) per window, or (t, y, None, None) for a short run."""
    if len(t) <= ENVELOPE_ABOVE:
        return t, y, None, None
    n = len(t) // ENVELOPE_WINDOWS
    m = n * ENVELOPE_WINDOWS
    tw = t[:m].reshape(ENVELOPE_WINDOWS, n).mean(axis=1)
    yw = y[:m].reshape(ENVELOPE_WINDOWS, n)
    return tw, yw.mean(axis=1), yw.min(axis=1), yw.max(axis=1)


def profile(ax, t, y, color, name):
    tw, mid, lo, hi = envelope(t, y)
    if lo is not None:
        ax.fill_between(tw, lo, hi, color=color, alpha=0.3, lw=0, label=f"{name}: min-max over {t[-1] / ENVELOPE_WINDOWS * 1e3:.0f} ms")
        ax.plot(tw, mid, color=color, lw=0.9, label=f"{name}: window mean")
    else:
        ax.plot(tw, mid, color=color, lw=0.9, label=name)


def colors(n):
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return [cycle[i % len(cycle)] for i in range(n)]


def error_plot(d, runs, names, title):
    keys = list(runs)
    fig, axes = plt.subplots(len(keys), 1, figsize=(8, 1.2 + 1.9 * len(keys)), sharex=True, sharey=True, squeeze=False)
    for ax, key, color in zip(axes[:, 0], keys, colors(len(keys))):
        r = runs[key]
        profile(ax, r["t_s"], r["vision_error_px"], color, label(key, names))
        if np.any(r["half_width_px"] > 0):
            ax.plot(r["t_s"], r["half_width_px"], "k--", lw=0.6, label="tube half-width")
        ax.set_ylabel("error (px)")
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(f"{title}: vision error profile")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "error.png"), dpi=110)
    plt.close(fig)


def profiles_plot(d, runs, names, title):
    keys = list(runs)
    fig, axes = plt.subplots(len(keys), 2, figsize=(10, 1.2 + 1.9 * len(keys)), sharex=True, squeeze=False)
    for row, key, color in zip(axes, keys, colors(len(keys))):
        r = runs[key]
        speed = np.hypot(r["v_x_m_s"], r["v_y_m_s"]) * 1e3
        force = np.hypot(r["f_meas_x_N"], r["f_meas_y_N"])
        profile(row[0], r["t_s"], speed, color, label(key, names))
        profile(row[1], r["t_s"], force, color, label(key, names))
        row[0].set_ylabel("speed (mm/s)")
        row[1].set_ylabel("|measured force| (N)")
        for ax in row:
            ax.legend(fontsize=7, loc="upper right")
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    axes[0, 0].set_title(f"{title}: speed")
    axes[0, 1].set_title("force")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "profiles.png"), dpi=110)
    plt.close(fig)


def stroke_width_pt(ax, fig, width_mm):
    """The line width, in points, that covers width_mm of the x axis."""
    x0, x1 = ax.get_xlim()
    px_per_mm = ax.get_window_extent().width / (x1 - x0)
    return width_mm * px_per_mm * 72.0 / fig.dpi


def trajectory_plot(d, runs, names, title, geometry):
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    first = next(iter(runs.values()))
    px, py = first["path_x_m"] * 1e3, first["path_y_m"] * 1e3
    handles = []
    ax.plot(px, py, color="0.45", lw=0.8, label="printed path")
    # Regions first, under the tool's path.
    g = geometry or {}
    if g.get("obstacle"):
        c = g["obstacle"]["center_m"]
        ax.add_patch(Circle((c[0] * 1e3, c[1] * 1e3), g["obstacle"]["radius_m"] * 1e3, color="tab:red", alpha=0.15,
                            label="obstacle"))
    if g.get("cone"):
        s, t, alpha = g["cone"]["start_m"], g["cone"]["target_m"], math.radians(g["cone"]["alpha_deg"])
        sx, sy, tx, ty = s[0] * 1e3, s[1] * 1e3, t[0] * 1e3, t[1] * 1e3
        length = math.hypot(tx - sx, ty - sy)
        nx, ny = -(ty - sy) / length, (tx - sx) / length
        half = length * math.tan(alpha)
        ax.add_patch(Polygon([(tx, ty), (sx + half * nx, sy + half * ny), (sx - half * nx, sy - half * ny)],
                             closed=True, color="tab:blue", alpha=0.15, label="cone"))
    if g.get("target_m"):
        t = g["target_m"]
        ax.plot(t[0] * 1e3, t[1] * 1e3, "*", color="tab:red", ms=13, label="target", zorder=5)
        if g.get("switch_radius_m"):
            ax.add_patch(Circle((t[0] * 1e3, t[1] * 1e3), g["switch_radius_m"] * 1e3, fill=False, ls=":",
                                color="tab:red", label=f"switching sphere, radius {g['switch_radius_m'] * 1e3:g} mm"))
    for n, (key, color) in enumerate(zip(runs, colors(len(runs)))):
        r = runs[key]
        x, y = r["tip_x_m"] * 1e3, r["tip_y_m"] * 1e3
        ax.plot(x, y, color=color, lw=0.9, label=f"tool tip, {label(key, names)}")
        ax.plot(x[0], y[0], "o", color=color, mec="k", ms=7, zorder=6)
        ax.plot(x[-1], y[-1], "s", color=color, mec="k", ms=7, zorder=6)
        # Where the fixture switched: the first tick of each new mode.
        seen = {r["mode"][0]} if r["mode"] else set()
        for i in range(1, len(r["mode"])):
            m = r["mode"][i]
            if m != r["mode"][i - 1] and m not in seen:
                seen.add(m)
                ax.plot(x[i], y[i], "D", color="gold", mec="k", ms=7, zorder=7)
                if n == 0:  # named once: the conditions switch at the same places
                        ax.annotate(f"{r['mode'][i - 1]} -> {m}", (x[i], y[i]), textcoords="offset points",
                                xytext=(6, 6 + 9 * len(seen)), fontsize=7)
    handles += [plt.Line2D([], [], ls="", marker="o", color="w", mec="k", ms=7, label="start"),
                plt.Line2D([], [], ls="", marker="s", color="w", mec="k", ms=7, label="end"),
                plt.Line2D([], [], ls="", marker="D", color="gold", mec="k", ms=7, label="mode switch")]
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    if g.get("tube_radius_m"):
        # The tube as a region: the path stroked at the tube's width, so that no
        # line joins its edges where the path turns.
        fig.canvas.draw()
        width = stroke_width_pt(ax, fig, 2 * g["tube_radius_m"] * 1e3)
        ax.plot(px, py, color="tab:green", alpha=0.18, lw=width, solid_capstyle="butt", solid_joinstyle="round",
                zorder=1)
        handles.append(Patch(color="tab:green", alpha=0.18, label=f"tube, radius {g['tube_radius_m'] * 1e3:.2f} mm"))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"{title}: trajectory")
    ax.grid(alpha=0.3)
    existing, texts = ax.get_legend_handles_labels()
    ax.legend(existing + handles, texts + [h.get_label() for h in handles], fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "trajectory.png"), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    runs, summary = load(d)
    runs = {k: r for k, r in runs.items() if len(r["t_s"]) > 0}
    if not runs:
        print("trace.csv has no task rows", file=sys.stderr)
        return 1
    names = names_of(summary)
    title = summary.get("scenario", "")
    error_plot(d, runs, names, title)
    trajectory_plot(d, runs, names, title, summary.get("geometry"))
    profiles_plot(d, runs, names, title)
    return 0


if __name__ == "__main__":
    sys.exit(main())
