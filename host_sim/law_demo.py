"""What each shipped fixture does to a push: runs `vfsim law` on probe pushes
and on a grid, prints a table, and writes one quiver plot per fixture.

usage: law_demo.py VFSIM EXAMPLES_DIR OUT_DIR   (run with /usr/bin/python3)
"""
import csv
import io
import math
import pathlib
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def run_law(vfsim, fixture, rows):
    text = "x,y,z,fx,fy,fz\n" + "".join(",".join(repr(v) for v in r) + "\n" for r in rows)
    res = subprocess.run([vfsim, "law", str(fixture)], input=text, capture_output=True, text=True)
    if res.returncode != 0:
        sys.exit(f"law_demo: vfsim law {fixture} failed: {res.stderr.strip()}")
    return list(csv.DictReader(io.StringIO(res.stdout)))


def main():
    vfsim, examples, out = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    out.mkdir(parents=True, exist_ok=True)
    probe = (0.0175, 0.034, 0.0)  # near the sine's crest, 1 mm below it
    pushes = {"push +x 1 N": (1.0, 0.0, 0.0), "push +y 1 N": (0.0, 1.0, 0.0), "push -y 1 N": (0.0, -1.0, 0.0)}
    print(f"vfsim law at ({probe[0]*1e3:.1f}, {probe[1]*1e3:.1f}) mm; velocities in mm/s")
    print(f"{'fixture':<10} {'push':<12} {'vx':>8} {'vy':>8} {'c_tau_eff':>9} {'mode':<11} {'err mm':>7}")
    for fixture in sorted(examples.glob("*.toml")):
        for name, f in pushes.items():
            r = run_law(vfsim, fixture, [probe + f])[0]
            print(f"{fixture.stem:<10} {name:<12} {float(r['vx'])*1e3:8.3f} {float(r['vy'])*1e3:8.3f} "
                  f"{float(r['c_tau_eff']):9.2f} {r['mode']:<11} {float(r['err_m'])*1e3:7.3f}")
        # The field: the velocity a 1 N push along +x meets across the workspace.
        grid = [(0.07 * i / 20, -0.045 + 0.09 * j / 18, 0.0, 1.0, 0.0, 0.0) for i in range(21) for j in range(19)]
        res = run_law(vfsim, fixture, grid)
        fig, ax = plt.subplots(figsize=(6, 4.5))
        ax.quiver([g[0] * 1e3 for g in grid], [g[1] * 1e3 for g in grid],
                  [float(r["vx"]) for r in res], [float(r["vy"]) for r in res], angles="xy")
        xs = [0.07 * i / 200 for i in range(201)]
        ax.plot([x * 1e3 for x in xs], [35 * math.sin(2 * math.pi * x / 0.07) for x in xs], "r-", lw=0.8,
                label="paper's sine path")
        ax.set(title=f"{fixture.stem}: velocity for a 1 N push along +x", xlabel="x (mm)", ylabel="y (mm)")
        ax.set_aspect("equal")
        ax.legend(loc="lower left", fontsize=7)
        fig.tight_layout()
        fig.savefig(out / f"law-{fixture.stem}.png", dpi=110)
        plt.close(fig)
    print(f"plots: {out}/law-*.png")


if __name__ == "__main__":
    main()
