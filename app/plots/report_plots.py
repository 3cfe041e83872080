# daasim report: PNG plots of a sweep's results (embedded in the daasim binary).
# usage: report_plots.py ROWS.csv OUT_DIR SECTIONS [PAPER.csv]  -- ROWS.csv: the ok rows of
# results.csv as daasim report read them (torn lines dropped, an empty eval.target_value
# filled with the default); SECTIONS: the report's sections, "jitter", "stabilization",
# "geometry", "daa", comma-separated; DAA.csv (with "daa"): the closed loop's ratios per part
# (part, metric, value, low, high) as the report computed them; PAPER.csv: the paper's figures to mark (study::PaperMarksCsv:
# target_value, kind, label, algorithm, outcome, figure, value, source). Writes the PNGs
# and prints one line per file written.
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

ALGOS = [("hmm", "HMM filter bank", "tab:blue"), ("viterbi", "Viterbi", "tab:orange")]


def num(s):
    try:
        v = float(s)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def mean_ci(values):
    n = len(values)
    if n == 0:
        return float("nan"), 0.0
    m = sum(values) / n
    if n < 2:
        return m, 0.0
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1))
    return m, 1.96 * sd / math.sqrt(n)


def save(fig, out_dir, name, rect=(0, 0, 1, 1)):
    path = os.path.join(out_dir, name)
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    print(path)


PAPER_MARKERS = {"success": "D", "failure": "X", "": "D"}


def mark_paper(ax, marks, xs_by_label, algo, kind, shown=None):
    """The paper's figures as black markers at their level's (or part's) x position; `shown`:
    the legend labels already given."""
    shown = set() if shown is None else shown
    before = len(shown)
    for m in marks:
        if m["kind"] != kind or m["algorithm"] != algo or m["label"] not in xs_by_label:
            continue
        v = num(m["value"])
        if v is None:
            continue
        outcome = m["outcome"]
        label = "paper" + (f" ({outcome})" if outcome else "")
        ax.plot([xs_by_label[m["label"]]], [v], linestyle="none", marker=PAPER_MARKERS.get(outcome, "D"),
                color="k", markersize=7, label=None if label in shown else label, zorder=5)
        shown.add(label)
    return len(shown) > before


def method(r):
    return r.get("stabilization.method") or ""


def jitter_plots(rows, out_dir, suffix="", title_note="", marks=()):
    # The jitter tables' rows: those without a compensation method (report.h: Method).
    rows = [r for r in rows if not method(r)]
    if not rows:
        return
    if "jitter.level" in rows[0]:
        levels = [lv for lv in ["none", "low", "moderate", "extreme"] if any(r.get("jitter.level") == lv for r in rows)]
        if levels:
            # One panel per algorithm on its own scale (the HMM's ΔDSNR is tens of times the
            # Viterbi filter's, as in the paper's Tables I and II), with the rule of thumb's
            # line 0.5·ΔDSNR_0 where low-jitter runs exist.
            fig, axes = plt.subplots(1, len(ALGOS), figsize=(10, 4.8))
            for ax, (a, label, colour) in zip(axes, ALGOS):
                ms, cis = [], []
                for lv in levels:
                    m, ci = mean_ci([v for v in (num(r.get(a + "_mean_delta_dsnr_db")) for r in rows
                                                 if r.get("jitter.level") == lv) if v is not None])
                    ms.append(m)
                    cis.append(ci)
                ax.bar(range(len(levels)), ms, 0.6, yerr=cis, capsize=4, color=colour)
                legend = mark_paper(ax, marks, {lv: i for i, lv in enumerate(levels)}, a, "jitter")
                if "low" in levels and math.isfinite(ms[levels.index("low")]):
                    ax.axhline(0.5 * ms[levels.index("low")], color="k", linestyle="--", linewidth=1,
                               label="rule of thumb: 0.5·ΔDSNR$_0$")
                    legend = True
                if legend:
                    # Below the panel: markers and bars may be anywhere in it.
                    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, fontsize="small",
                              numpoints=1)
                ax.axhline(0, color="grey", linewidth=0.5)
                ax.set_xticks(range(len(levels)))
                ax.set_xticklabels(levels)
                ax.set_xlabel("jitter level")
                ax.set_ylabel("mean ΔDSNR [dB] (95% CI)")
                ax.set_title(label + title_note)
            fig.suptitle("ΔDSNR by jitter level")
            save(fig, out_dir, "delta_dsnr_by_level" + suffix + ".png")
    mag = [r for r in rows if r.get("jitter.level") == "custom" and num(r.get("jitter.max_px")) is not None]
    if mag:
        # ΔDSNR per algorithm on its own scale (see the levels plot), tracking on a shared one.
        fig, axes = plt.subplots(1, len(ALGOS) + 1, figsize=(14, 4))
        track_ax = axes[-1]
        for ax, (a, label, colour) in zip(axes, ALGOS):
            xs = sorted({num(r["jitter.max_px"]) for r in mag})
            ms, cis, tr = [], [], []
            for x in xs:
                sel = [r for r in mag if num(r["jitter.max_px"]) == x]
                m, ci = mean_ci([v for v in (num(r.get(a + "_mean_delta_dsnr_db")) for r in sel) if v is not None])
                ms.append(m)
                cis.append(ci)
                t = [v for v in (num(r.get(a + "_tracking_fraction")) for r in sel) if v is not None]
                tr.append(sum(t) / len(t) if t else float("nan"))
            ax.errorbar(xs, ms, yerr=cis, marker="o", capsize=3, color=colour)
            ax.axhline(0, color="grey", linewidth=0.5)
            ax.set_xlabel("jitter magnitude [px/frame]")
            ax.set_ylabel("mean ΔDSNR [dB] (95% CI)")
            ax.set_title(label + ": ΔDSNR" + title_note)
            track_ax.plot(xs, tr, marker="o", label=label, color=colour)
        track_ax.set_xlabel("jitter magnitude [px/frame]")
        track_ax.set_ylabel("tracking fraction")
        track_ax.set_ylim(-0.02, 1.02)
        track_ax.set_title("tracking vs jitter magnitude")
        track_ax.legend()
        save(fig, out_dir, "jitter_magnitude" + suffix + ".png")


METHOD_COLOURS = {"none": "tab:grey", "image": "tab:blue", "phase": "tab:purple", "gyro": "tab:green",
                  "hybrid": "tab:red"}
LEVEL_MARKERS = {"none": "s", "low": "o", "moderate": "^", "extreme": "v"}


def stabilization_plots(rows, out_dir, suffix="", title_note=""):
    rows = [r for r in rows if method(r) and num(r.get("stab_residual_rms_px")) is not None]
    if not rows:
        return
    methods = []
    for r in rows:
        if method(r) not in methods:
            methods.append(method(r))
    by_level = any(r.get("jitter.level") for r in rows)
    key = (lambda r: r.get("jitter.level") or "") if by_level else (lambda r: r["part"])
    conditions = []
    for r in rows:
        if key(r) not in conditions:
            conditions.append(key(r))
    markers = {c: LEVEL_MARKERS.get(c, "os^vDP*"[i % 7]) for i, c in enumerate(conditions)}
    fig, axes = plt.subplots(1, len(ALGOS), figsize=(12, 4.8), sharey=True)
    for ax, (a, label, _) in zip(axes, ALGOS):
        for i, m in enumerate(methods):
            colour = METHOD_COLOURS.get(m, "C%d" % i)
            sel = [r for r in rows if method(r) == m and num(r.get(a + "_tracking_fraction")) is not None]
            if not sel:
                continue
            ax.scatter([num(r["stab_residual_rms_px"]) for r in sel], [num(r[a + "_tracking_fraction"]) for r in sel],
                       s=12, color=colour, alpha=0.35, linewidths=0)
            mx, my = [], []
            for c in conditions:
                cs = [r for r in sel if key(r) == c]
                if not cs:
                    continue
                mx.append(sum(num(r["stab_residual_rms_px"]) for r in cs) / len(cs))
                my.append(sum(num(r[a + "_tracking_fraction"]) for r in cs) / len(cs))
                ax.plot([mx[-1]], [my[-1]], linestyle="none", marker=markers[c], markersize=8, color=colour,
                        markeredgecolor="k", markeredgewidth=0.5)
            ax.plot(mx, my, color=colour, linewidth=1, label=m)
        ax.axhline(0.5, color="k", linestyle=":", linewidth=1)
        ax.set_xlabel("residual motion after compensation, RMS [px/frame]")
        ax.set_ylabel("tracking fraction")
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(label + title_note)
    # Colour: the method (lines join its conditions); marker: the jitter condition (or part).
    handles, labels = axes[0].get_legend_handles_labels()
    for c in conditions:
        handles.append(plt.Line2D([], [], linestyle="none", marker=markers[c], color="w", markeredgecolor="k",
                                  markersize=8))
        labels.append(c)
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 9), fontsize="small", numpoints=1)
    fig.suptitle("Tracking vs residual motion per compensation method")
    save(fig, out_dir, "tracking_vs_residual" + suffix + ".png", rect=(0, 0.07, 1, 1))


def geometry_plots(rows, out_dir, suffix="", title_note="", marks=()):
    if any(method(r) for r in rows):
        geometry_by_method_plots(rows, out_dir, suffix, title_note, marks)
        return
    parts = sorted({r["part"] for r in rows})
    ranges = {}
    for p in parts:
        for a, _, _ in ALGOS:
            ranges[(p, a)] = [v for v in (num(r.get(a + "_detection_range_m")) for r in rows if r["part"] == p)
                              if v is not None]
    if not any(ranges.values()):
        return
    fig, ax = plt.subplots(figsize=(6.4, 4))
    data, labels, xs = [], [], {}
    for (p, a), v in ranges.items():
        if v:
            data.append(v)
            labels.append(p + "\n" + a)
            xs.setdefault(a, {})[p] = len(data)
    ax.boxplot(data)
    legend, shown = False, set()
    for a, _, _ in ALGOS:
        legend |= mark_paper(ax, marks, xs.get(a, {}), a, "geometry", shown)
    if legend:
        ax.legend(loc="best", fontsize="small", numpoints=1)
    ax.set_xticks(range(1, len(labels) + 1))
    ax.set_xticklabels(labels)
    ax.set_ylabel("detection range [m]")
    ax.set_title("Detection range per geometry and algorithm" + title_note)
    save(fig, out_dir, "detection_range" + suffix + ".png")
    fig, ax = plt.subplots(figsize=(6.4, 4))
    top = max(max(v) for v in ranges.values() if v)
    grid = [top * i / 100 for i in range(101)]
    for (p, a), v in ranges.items():
        n = sum(1 for r in rows if r["part"] == p)
        if n == 0:
            continue
        ax.plot(grid, [sum(1 for x in v if x >= g) / n for g in grid], label=f"{p} {a}")
    ax.set_xlabel("range [m]")
    ax.set_ylabel("P(detected at this range or farther)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("Probability of detection vs range" + title_note)
    ax.legend()
    save(fig, out_dir, "detection_probability" + suffix + ".png")


def ordered(values):
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


def geometry_by_method_plots(rows, out_dir, suffix="", title_note="", marks=()):
    """Parts (engagements) x stabilization.method: one panel per part, the methods along x,
    both algorithms side by side; the paper's marks keyed "part method" (report.h:
    GeometryLabel)."""
    parts = ordered(r["part"] for r in rows)
    methods = ordered(method(r) for r in rows)
    ranges, runs = {}, {}
    for p in parts:
        for m in methods:
            sel = [r for r in rows if r["part"] == p and method(r) == m]
            for a, _, _ in ALGOS:
                runs[(p, m, a)] = sum(1 for r in sel if r.get(a + "_frames_in_view"))
                ranges[(p, m, a)] = [v for v in (num(r.get(a + "_detection_range_m")) for r in sel) if v is not None]
    if not any(ranges.values()):
        return
    fig, axes = plt.subplots(1, len(parts), figsize=(max(6.4, 3.6 * len(parts)), 4.6), sharey=True,
                             squeeze=False)
    shown = set()
    for ax, p in zip(axes[0], parts):
        for k, (a, _, colour) in enumerate(ALGOS):
            offset = (k - (len(ALGOS) - 1) / 2) * 0.36
            xs = {p + " " + m: i + offset for i, m in enumerate(methods)}
            data = [(i + offset, ranges[(p, m, a)]) for i, m in enumerate(methods) if ranges[(p, m, a)]]
            if data:
                bp = ax.boxplot([v for _, v in data], positions=[x for x, _ in data], widths=0.3,
                                patch_artist=True, manage_ticks=False,
                                medianprops=dict(color=colour, linewidth=2))
                for b in bp["boxes"]:
                    b.set_facecolor(colour)
                    b.set_alpha(0.35)
            mark_paper(ax, marks, xs, a, "geometry", shown)
        ax.set_xticks(range(len(methods)))
        ax.set_xticklabels(methods)
        ax.set_xlim(-0.6, len(methods) - 0.4)
        ax.set_xlabel("stabilization.method")
        ax.set_title(p + title_note)
    axes[0][0].set_ylabel("detection range [m]")
    handles = [matplotlib.patches.Patch(facecolor=c, alpha=0.6, label=lb) for _, lb, c in ALGOS]
    for ax in axes[0]:
        for h, lb in zip(*ax.get_legend_handles_labels()):
            if lb not in [x.get_label() for x in handles]:
                handles.append(h)
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize="small", numpoints=1)
    fig.suptitle("Detection range per engagement, compensation method and algorithm")
    save(fig, out_dir, "detection_range" + suffix + ".png", rect=(0, 0.07, 1, 1))
    fig, axes = plt.subplots(1, len(parts), figsize=(max(6.4, 3.6 * len(parts)), 4.4), sharey=True,
                             squeeze=False)
    top = max(max(v) for v in ranges.values() if v)
    grid = [top * i / 100 for i in range(101)]
    for ax, p in zip(axes[0], parts):
        for i, m in enumerate(methods):
            for (a, label, _), style in zip(ALGOS, ["-", "--"]):
                n = runs[(p, m, a)]
                if n == 0:
                    continue
                v = ranges[(p, m, a)]
                ax.plot(grid, [sum(1 for x in v if x >= g) / n for g in grid], linestyle=style,
                        color=METHOD_COLOURS.get(m, "C%d" % i), label=f"{m} {a}")
        ax.set_xlabel("range [m]")
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(p + title_note)
    axes[0][0].set_ylabel("P(detected at this range or farther)")
    axes[0][-1].legend(fontsize="x-small", ncol=2)
    fig.suptitle("Probability of detection vs range per engagement and compensation method")
    save(fig, out_dir, "detection_probability" + suffix + ".png")


def daa_plots(rows, ratios, out_dir):
    """The closed loop: each part's risk ratio and LoWC ratios with their bootstrap CIs, and
    the weighted distribution of the alert's lead before the unequipped DO-365 LoWC."""
    parts = []
    for r in ratios:
        if r["part"] not in parts:
            parts.append(r["part"])
    metrics = [("nmac", "risk ratio (NMAC)"), ("astm_f3442", "LoWC ratio, ASTM F3442"),
               ("do365_noncoop", "LoWC ratio, DO-365 non-coop")]
    fig, (ax, lead) = plt.subplots(1, 2, figsize=(12, 4.2))
    width = 0.8 / len(metrics)
    for j, (key, label) in enumerate(metrics):
        xs, ys, lo, hi = [], [], [], []
        for i, part in enumerate(parts):
            for r in ratios:
                if r["part"] == part and r["metric"] == key and num(r["value"]) is not None:
                    v = num(r["value"])
                    xs.append(i + (j - 1) * width)
                    ys.append(v)
                    low, high = num(r["low"]), num(r["high"])
                    lo.append(v - low if low is not None else 0)
                    hi.append(high - v if high is not None else 0)
        ax.errorbar(xs, ys, yerr=[lo, hi], fmt="o", capsize=3, label=label)
    ax.axhline(1, color="k", lw=0.8, ls="--")
    ax.set_xticks(range(len(parts)))
    ax.set_xticklabels(parts)
    ax.set_ylabel("equipped / unequipped (weighted)")
    ax.set_title("risk ratio and loss-of-well-clear ratios, 95 % bootstrap CI")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    for part in parts:
        pr = [r for r in rows if r.get("part") == part]
        leads = [(num(r.get("daa_alert_lead_lowc_do365_s")), num(r.get("daa_weight")) or 1) for r in pr]
        leads = [(v, w) for v, w in leads if v is not None]
        if leads:
            lead.hist([v for v, _ in leads], bins=20, weights=[w for _, w in leads], histtype="step",
                      density=True, lw=1.4, label=f"{part} ({len(leads)} alerted)")
    for t, label in ((55, "DO-365B corrective 55 s"), (25, "warning 25 s"), (12.5, "paper 12.5 s")):
        lead.axvline(t, color="0.4", ls=":", lw=0.9)
        lead.text(t, 0.98, label, rotation=90, va="top", ha="right", fontsize=7,
                  transform=lead.get_xaxis_transform())
    lead.set_xlabel("corrective alert before the unequipped DO-365 loss of well clear [s]")
    lead.set_ylabel("weighted density")
    lead.set_title("alert lead time")
    lead.grid(alpha=0.3)
    lead.legend(fontsize=8)
    save(fig, out_dir, "daa_risk_ratio.png")


def main():
    path, out_dir, sections = sys.argv[1], sys.argv[2], sys.argv[3].split(",")
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status") == "ok"]
    marks = []
    if len(sys.argv) > 4:
        with open(sys.argv[4], newline="") as f:
            marks = list(csv.DictReader(f))
    ratios = []
    if len(sys.argv) > 5:
        with open(sys.argv[5], newline="") as f:
            ratios = list(csv.DictReader(f))
    os.makedirs(out_dir, exist_ok=True)
    if not rows:
        return
    # Not pooled across P_T definitions (eval.target_value), as in the report's tables.
    values = sorted({r.get("eval.target_value") or "" for r in rows})
    groups = [("", "", rows)] if len(values) < 2 else [
        ("_" + v, f" (P_T = {v})", [r for r in rows if r.get("eval.target_value") == v]) for v in values]
    for suffix, note, group in groups:
        tv = suffix[1:]
        group_marks = [m for m in marks if m["target_value"] == tv]
        if "jitter" in sections:
            jitter_plots(group, out_dir, suffix, note, group_marks)
        if "stabilization" in sections:
            stabilization_plots(group, out_dir, suffix, note)
        if "geometry" in sections:
            geometry_plots(group, out_dir, suffix, note, group_marks)
    if "daa" in sections and ratios:
        daa_plots(rows, ratios, out_dir)


if __name__ == "__main__":
    main()
