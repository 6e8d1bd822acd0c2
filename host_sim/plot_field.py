#!/usr/bin/python3
"""Draws the data of `vfsim field` (host_sim/src/field_command.hpp).

    /usr/bin/python3 host_sim/plot_field.py FIELD.csv FIELD.geom.csv OUT.png

Background: how isotropic the admittance is at each point, the smallest over
the largest response to a push of fixed size in 16 directions (1: isotropic,
0: a hard direction). Black line: the wall (tube, cone, plane) or the path;
dashed: the inner edge of the switching band. Arrows: the velocity for the
given push (named in the legend and the title, and drawn in red in the
corner). Rings (every few points): the velocities of the 16 pushes, the
admittance's shape there. Units on the axes are mm.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_grid(path):
    with open(path) as f:
        meta_line = f.readline().lstrip("# ").strip()
        meta = dict(item.split("=", 1) for item in meta_line.split(" ") if "=" in item)
        rows = list(csv.DictReader(f))
    return meta, rows


def main(grid_path, geom_path, out_path):
    meta, rows = read_grid(grid_path)
    xs = sorted({float(r["x"]) for r in rows})
    ys = sorted({float(r["y"]) for r in rows})
    nx, ny = len(xs), len(ys)
    iso = np.array([float(r["iso"]) for r in rows]).reshape(ny, nx)
    level = np.array([float(r["level"]) for r in rows]).reshape(ny, nx)
    X = np.array([float(r["x"]) for r in rows]).reshape(ny, nx) * 1e3
    Y = np.array([float(r["y"]) for r in rows]).reshape(ny, nx) * 1e3
    VX = np.array([float(r["vx"]) for r in rows]).reshape(ny, nx)
    VY = np.array([float(r["vy"]) for r in rows]).reshape(ny, nx)

    fig, ax = plt.subplots(figsize=(7, 6.2))
    extent = (xs[0] * 1e3, xs[-1] * 1e3, ys[0] * 1e3, ys[-1] * 1e3)
    im = ax.imshow(iso, origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=1, aspect="equal")
    fig.colorbar(im, ax=ax, shrink=0.8, label="isotropy: min / max response over push directions")

    kind = meta.get("kind", "")
    eps = float(meta.get("epsilon", "0") or 0)
    if np.isfinite(level).any():
        if kind in ("tube", "cone", "plane", "target"):
            ax.contour(X, Y, level, levels=[0.0], colors="black", linewidths=1.5)
        if eps > 0:
            ax.contour(X, Y, level, levels=[-eps], colors="white", linewidths=1.0, linestyles="dashed")

    with open(geom_path) as f:
        geom = list(csv.DictReader(f))
    path = [(float(g["x"]) * 1e3, float(g["y"]) * 1e3) for g in geom if g["what"] == "path"]
    if path:
        px, py = zip(*path)
        ax.plot(px, py, color="black" if kind in ("curve", "task") else "0.6", linewidth=1.2)
    for g in geom:
        x, y = float(g["x"]) * 1e3, float(g["y"]) * 1e3
        if g["what"] == "target":
            ax.plot(x, y, marker="*", color="red", markersize=12)
        elif g["what"] == "start":
            ax.plot(x, y, marker="o", color="orange", markersize=7)
        elif g["what"].startswith("sphere_"):
            radius = float(g["what"][len("sphere_"):]) * 1e3
            ax.add_patch(plt.Circle((x, y), radius, fill=False, color="red", linestyle=":"))

    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    push = meta.get("push", "1,0,0")
    if push == "toward_target":
        push_text = "1 N toward the target"
    else:
        f = [float(v) for v in push.split(",")]
        push_text = f"f = ({f[0]:g}, {f[1]:g}, {f[2]:g}) N"
    legend = [Line2D([], [], color="white", marker=r"$\rightarrow$", ls="", ms=12, mec="k",
                     label=f"velocity for the push {push_text}"),
              Patch(facecolor="none", edgecolor="orange", label="velocities of 16 pushes of that size (admittance shape)")]
    if kind in ("tube", "cone", "plane", "target"):
        legend.append(Line2D([], [], color="black", lw=1.5, label="wall (level 0)"))
    if eps > 0:
        legend.append(Line2D([], [], color="white", lw=1.0, ls="--", label="inner edge of the band (epsilon)"))
    if path:
        legend.append(Line2D([], [], color="black" if kind in ("curve", "task") else "0.6", lw=1.2, label="path"))
    if any(g["what"] == "target" for g in geom):
        legend.append(Line2D([], [], color="red", marker="*", ls="", ms=10, label="target"))
    if any(g["what"] == "start" for g in geom):
        legend.append(Line2D([], [], color="orange", marker="o", ls="", ms=7, label="cone start"))
    if any(g["what"].startswith("sphere_") for g in geom):
        legend.append(Line2D([], [], color="red", ls=":", label="switching sphere"))
    if push != "toward_target":
        # The push itself, in the corner: its direction in the x-y plane.
        fx, fy = f[0], f[1]
        n = math.hypot(fx, fy)
        if n > 0:
            ax.text(0.9, 0.1, "     push     \n\n\n", transform=ax.transAxes, ha="center", va="center", fontsize=8,
                    color="red", bbox=dict(boxstyle="round", facecolor="white", alpha=0.85))
            ax.annotate("", xy=(0.9 + 0.045 * fx / n, 0.08 + 0.045 * fy / n), xytext=(0.9 - 0.045 * fx / n, 0.08 - 0.045 * fy / n),
                        xycoords="axes fraction", arrowprops=dict(arrowstyle="-|>", color="red", lw=2))

    step = max(1, nx // 20)
    speed = np.hypot(VX, VY)
    scale = np.nanmax(speed[::step, ::step]) if np.nanmax(speed) > 0 else 1.0
    ax.quiver(X[::step, ::step], Y[::step, ::step], VX[::step, ::step], VY[::step, ::step],
              color="white", scale=scale * 22, width=0.004)

    ring_step = max(1, nx // 8)
    cell = (xs[-1] - xs[0]) * 1e3 / (nx - 1) * ring_step * 0.42
    ring_keys = [(f"r{k}x", f"r{k}y") for k in range(16)]
    ring_scale = max(max(math.hypot(float(r[a]), float(r[b])) for a, b in ring_keys) for r in rows) or 1.0
    for j in range(0, ny, ring_step):
        for i in range(0, nx, ring_step):
            r = rows[j * nx + i]
            rx = [float(X[j, i]) + float(r[a]) / ring_scale * cell for a, _ in ring_keys]
            ry = [float(Y[j, i]) + float(r[b]) / ring_scale * cell for _, b in ring_keys]
            ax.fill(rx + rx[:1], ry + ry[:1], facecolor="none", edgecolor="orange", linewidth=0.8)

    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"vfsim field: {kind} ({meta.get('file', '')}), push {push_text}", fontsize=9)
    ax.legend(handles=legend, fontsize=7, loc="upper left", framealpha=0.85)
    fig.tight_layout()
    fig.savefig(out_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: plot_field.py FIELD.csv FIELD.geom.csv OUT.png")
    main(sys.argv[1], sys.argv[2], sys.argv[3])
