#!/usr/bin/python3
"""Ten-second runs of the shipped film scenes, and the figures a TD asks for over them.

Runs `rime sim` on each scene for frames 0-300 (10 s at 30 fps) into a temporary directory,
reads its per-frame verbose log (liquid volume, surfactant amount, L's thickness range, the
guard's reductions), prints a table and writes a CSV and a chart.

Usage (from the repository root; the chart needs /usr/bin/python3 for matplotlib):
    /usr/bin/python3 tools/film_long_run.py [--rime build/bin/rime] [--frames 0-300]
        [--device cpu] [--threads 2] [--csv out/film/long_runs.csv]
        [--png docs/figures/film/long_runs.png] [scenes/film/catenoid.toml ...]
"""
import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import time

SCENES = [
    "scenes/film/floating_bubble_sphere.toml",
    "scenes/film/floating_bubble_ellipsoid.toml",
    "scenes/film/swaying_dome_wind.toml",
    "scenes/film/catenoid.toml",
    "scenes/film/star_frame.toml",
]

FRAME = re.compile(
    r"frame (\d+) \(t = ([-+.\deE]+) s, (\d+) substeps, (\d+) guard reductions\): liquid "
    r"([-+.\deE]+) m\^3, surfactant ([-+.\deE]+) mol, thickness ([-+.\deE]+) to ([-+.\deE]+) m")


def run_scene(rime, scene, frames, device, threads):
    rows = []
    with tempfile.TemporaryDirectory() as out:
        cmd = [rime, "sim", scene, "-o", out, "--frames", frames, "--device", device,
               "--threads", str(threads), "--log-level", "verbose"]
        start = time.monotonic()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        error = ""
        for line in proc.stdout:
            m = FRAME.search(line)
            if m:
                rows.append([float(g) for g in m.groups()])
                # Keep the disk small: a frame's caches are not needed once logged.
                for name in os.listdir(out):
                    if name.endswith((".vdb", ".glb", ".ckpt")):
                        os.remove(os.path.join(out, name))
            elif "error" in line:
                error = line.strip()
        proc.wait()
        seconds = time.monotonic() - start
    return rows, proc.returncode, error, seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="*", default=SCENES)
    ap.add_argument("--rime", default="build/bin/rime")
    ap.add_argument("--frames", default="0-300")
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--csv", default="out/film/long_runs.csv")
    ap.add_argument("--png", default="")
    args = ap.parse_args()
    results = {}
    for scene in args.scenes:
        rows, rc, error, seconds = run_scene(args.rime, scene, args.frames, args.device,
                                             args.threads)
        results[scene] = rows
        name = os.path.basename(scene)
        if not rows:
            print(f"{name}: no frame written (exit {rc}) {error}")
            continue
        v0, s0 = rows[0][4], rows[0][5]
        last = rows[-1]
        print(f"{name}: exit {rc}, {int(last[0])} frames to t = {last[1]:.3f} s in {seconds:.0f} s, "
              f"{int(last[2])} substeps ({last[2] / max(last[0], 1):.2f} a frame), "
              f"{int(last[3])} guard reductions; volume drift {last[4] / v0 - 1:+.2e}, "
              f"surfactant drift {last[5] / s0 - 1:+.2e}; L thickness over the run "
              f"{min(r[6] for r in rows) * 1e9:.0f} to {max(r[7] for r in rows) * 1e9:.0f} nm"
              + (f"; {error}" if rc else ""))
        sys.stdout.flush()
    os.makedirs(os.path.dirname(args.csv) or ".", exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["scene", "frame", "time_s", "substeps", "guard_reductions", "liquid_m3",
                    "surfactant_mol", "thickness_min_m", "thickness_max_m"])
        for scene, rows in results.items():
            for r in rows:
                w.writerow([os.path.basename(scene)] + r[:8])
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
        for scene, rows in results.items():
            if not rows:
                continue
            label = os.path.basename(scene).replace(".toml", "")
            t = [r[1] for r in rows]
            ax[0].plot(t, [r[6] * 1e9 for r in rows], label=label)
            ax[0].plot(t, [r[7] * 1e9 for r in rows], color=ax[0].lines[-1].get_color(), ls="--")
            ax[1].plot(t, [abs(r[4] / rows[0][4] - 1) + 1e-17 for r in rows], label=label)
            ax[1].plot(t, [abs(r[5] / rows[0][5] - 1) + 1e-17 for r in rows],
                       color=ax[1].lines[-1].get_color(), ls=":")
            ax[2].plot(t, [r[2] / max(r[0], 1) for r in rows], label=label)
        ax[0].set(xlabel="t (s)", ylabel="L thickness (nm): min (solid), max (dashed)",
                  yscale="log")
        ax[1].set(xlabel="t (s)", ylabel="|relative drift|: volume (solid), surfactant (dotted)",
                  yscale="log")
        ax[2].set(xlabel="t (s)", ylabel="substeps a frame (cumulative mean)")
        ax[0].legend(fontsize=8)
        fig.tight_layout()
        os.makedirs(os.path.dirname(args.png) or ".", exist_ok=True)
        fig.savefig(args.png, dpi=110)
        print("wrote", args.png)


if __name__ == "__main__":
    main()
