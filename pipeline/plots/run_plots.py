#!/usr/bin/env python3
"""Plots of one `daasim run`: reads truth.csv, detections.csv and summary.json in a run
folder and writes PNGs beside them. daasim runs this itself (the script is embedded in
the binary); it can also be run by hand: python3 run_plots.py OUT_DIR."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"hmm": "tab:blue", "viterbi": "tab:orange"}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def column(rows, key):
    return [float(r[key]) for r in rows]


def plot_closed_loop(run_dir, summary, name):
    """Both trajectories from above and the separation against time, with the alert."""
    path = os.path.join(run_dir, "daa_trajectories.csv")
    if not os.path.exists(path) or "daa" not in summary:
        return
    rows = read_csv(path)
    daa = summary["daa"]
    fig, (top, sep) = plt.subplots(1, 2, figsize=(12, 4.5))
    for run, style in (("unequipped", "--"), ("equipped", "-")):
        r = [x for x in rows if x["run"] == run]
        if not r:
            continue
        top.plot(column(r, "ownship_e_m"), column(r, "ownship_n_m"), style, color="tab:blue",
                 lw=1.2, label=f"ownship, {run}")
        h = [((float(x["intruder_e_m"]) - float(x["ownship_e_m"])) ** 2 +
              (float(x["intruder_n_m"]) - float(x["ownship_n_m"])) ** 2) ** 0.5 for x in r]
        sep.plot(column(r, "t_s"), h, style, color="tab:blue", lw=1.2,
                 label=f"horizontal separation, {run}")
        if run == "unequipped":
            top.plot(column(r, "intruder_e_m"), column(r, "intruder_n_m"), color="tab:red",
                     lw=1.2, label="intruder")
    for t, label, colour in ((daa.get("t_trigger_s"), "alert", "tab:red"),
                             (daa.get("t_manoeuvre_start_s"), "manoeuvre", "tab:green")):
        if t is not None:
            sep.axvline(t, color=colour, lw=1, label=f"{label} at {t:.1f} s")
    sep.axhline(152.4, color="k", ls=":", lw=0.8, label="NMAC 500 ft")
    sep.axhline(670.56, color="0.5", ls=":", lw=0.8, label="DO-365 well clear 2200 ft")
    top.set_xlabel("east [m]")
    top.set_ylabel("north [m]")
    top.set_aspect("equal", adjustable="datalim")
    top.set_title(f"{name}: trajectories from above")
    sep.set_xlabel("time [s]")
    sep.set_ylabel("horizontal separation [m]")
    sep.set_yscale("log")
    sep.set_title("separation and the alert timeline")
    for ax in (top, sep):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "closed_loop.png"), dpi=110)
    plt.close(fig)


def main(run_dir):
    truth = read_csv(os.path.join(run_dir, "truth.csv"))
    detections = read_csv(os.path.join(run_dir, "detections.csv"))
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    algorithms = [a for a in ("hmm", "viterbi") if any(d["algorithm"] == a for d in detections)]
    name0 = summary.get("scenario", {}).get("name", os.path.basename(run_dir.rstrip("/")))
    plot_closed_loop(run_dir, summary, name0)
    by_algo = {a: [d for d in detections if d["algorithm"] == a] for a in algorithms}
    name = summary.get("scenario", {}).get("name", os.path.basename(run_dir.rstrip("/")))

    # 1. Statistic against range, one axis per algorithm (their scales differ by decades).
    fig, axes = plt.subplots(len(algorithms), 1, figsize=(8, 3.2 * len(algorithms)), squeeze=False)
    for ax, a in zip(axes[:, 0], algorithms):
        rows = by_algo[a]
        ax.plot(column(rows, "range_m"), column(rows, "statistic"), color=COLOURS[a], lw=1.2,
                label=f"{a} statistic")
        result = summary["algorithms"][a]
        ax.axhline(result["threshold"], color="k", ls="--", lw=0.8, label="operational threshold")
        if result["consistent_detection"]:
            ax.axvline(result["detection_range_m"], color="tab:green", lw=1,
                       label=f"consistent detection {result['detection_range_m']:.0f} m")
        ax.set_xlabel("range to intruder [m]")
        ax.set_ylabel("η (HMM)" if a == "hmm" else "λ (Viterbi)")
        ax.invert_xaxis()
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0, 0].set_title(f"{name}: detector statistic as the intruder closes")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "statistic_vs_range.png"), dpi=110)
    plt.close(fig)

    # 2. ΔDSNR against time.
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for a in algorithms:
        rows = by_algo[a]
        ax.plot(column(rows, "t_s"), column(rows, "delta_dsnr_db"), color=COLOURS[a], lw=1, label=a)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("ΔDSNR [dB]")
    ax.set_title(f"{name}: ΔDSNR = 20 log10(P_T / P_F)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "delta_dsnr_vs_time.png"), dpi=110)
    plt.close(fig)

    # 3. Image-plane track of truth and estimates.
    width, height = summary["image"]["width"], summary["image"]["height"]
    fig, ax = plt.subplots(figsize=(8, 8 * height / width + 0.6))
    seen = [r for r in truth if r["in_view"] == "1"]
    ax.plot(column(seen, "img_u_px"), column(seen, "img_v_px"), "k-", lw=2, label="truth")
    for a in algorithms:
        rows = by_algo[a]
        ax.scatter(column(rows, "col"), column(rows, "row"), s=4, color=COLOURS[a], alpha=0.6,
                   label=f"{a} estimate")
    ax.set_xlim(0, width - 1)
    ax.set_ylim(height - 1, 0)
    ax.set_aspect("equal")
    ax.set_xlabel("u [px]")
    ax.set_ylabel("v [px]")
    ax.set_title(f"{name}: image-plane track")
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(run_dir, "image_track.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: run_plots.py RUN_DIR")
    main(sys.argv[1])
