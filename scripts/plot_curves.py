#!/usr/bin/env python3
"""Training curves of a sweep, like the paper's Figures 4-9.

Reads <sweep>/runs/*/metrics.csv (one row per finished episode) and each run's summary.json, and
writes into <sweep>/plots/:
  curves__<env>__<variant>__clip<c>.png   smoothed episode return and smoothed TD loss vs step, one
                                          line per model (mean over seeds) with a band over seeds;
                                          random / best-constant baselines as horizontal lines
  ablation__<env>__<model>__clip<c>.png   the same with one line per variant (only when the sweep
                                          has several variants of that model)
  summary__<metric>.png                   per env: the summary metric per (model, variant, clip),
                                          mean +/- sample std (n-1) over seeds, each seed as a dot

Seeds end episodes at different steps, so each seed's curve is interpolated onto a common step grid
(over the step range all seeds of the line cover) before the mean and band are taken.

Smoothing of the curves (--smoothing; docs/statistics.md, "Two smoothings"):
  ema          (default) the metrics.csv columns smoothed_return and smoothed_td_loss, the trainer's EMA
               started at the first episode: s_1 = r_1, s_k = w*s_(k-1) + (1-w)*r_k
  tensorboard  TensorBoard's debiased EMA, recomputed from episode_return and td_loss: a = 0, n = 0; for
               each finite v: a = w*a + (1-w)*v, n += 1, t = a/(1-w^n); non-finite values pass through;
               a series whose values all equal the first is returned unchanged (core::tensorboard_smooth)
w is --smoothing-weight, by default each run's config.yaml run.smoothing (0.9 when absent). With
--smoothing ema and an explicit --smoothing-weight the EMA is recomputed from the raw columns too.

Usage: .venv/bin/python scripts/plot_curves.py SWEEP_DIR [--band std|minmax|none]
       [--metric mean_smoothed_return] [--out DIR] [--points 300]
       [--smoothing ema|tensorboard] [--smoothing-weight W]
       .venv/bin/python scripts/plot_curves.py --self-test [SWEEP_DIR]
"""
import argparse
import csv
import json
import math
import os
import sys
import warnings
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")  # files only; no display on servers
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from report_names import MODEL_COLORS, MODEL_NAMES, MODEL_ORDER, VARIANT_NAMES, VARIANT_ORDER  # noqa: E402

REQUIRED_COLUMNS = ["step", "episode_return", "smoothed_return", "td_loss", "smoothed_td_loss"]
DEFAULT_SMOOTHING_WEIGHT = 0.9  # run.smoothing's default (docs/configuration.md)
SMOOTHING_NAMES = {"ema": "EMA", "tensorboard": "TensorBoard smoothing"}


def fail(msg):
    print("plot_curves: error: " + msg, file=sys.stderr)
    sys.exit(2)


def display_model(m):
    if m.startswith("constant:"):
        return "Constant action " + m[len("constant:"):]
    return MODEL_NAMES.get(m, m)


def model_key(m):
    return (MODEL_ORDER.index(m) if m in MODEL_ORDER else len(MODEL_ORDER), m)


def variant_key(v):
    return (VARIANT_ORDER.index(v) if v in VARIANT_ORDER else len(VARIANT_ORDER), v)


def clip_text(c):
    return "none" if c == 0 else ("%.1f" % c if abs(round(c, 1) - c) < 1e-9 else "%g" % c)


def read_summary(path):
    try:
        with open(path) as f:
            s = json.load(f)
    except (OSError, ValueError) as e:
        fail("%s: cannot read summary.json: %s" % (path, e))
    for key, typ in [("env", str), ("model", str), ("variant", str), ("clip", (int, float)), ("seed", int)]:
        if key not in s:
            fail("%s: missing key '%s'" % (path, key))
        if not isinstance(s[key], typ):
            fail("%s: key '%s': expected %s, got %r" % (path, key, getattr(typ, "__name__", "a number"), s[key]))
    return s


def read_metrics(path):
    """Columns of metrics.csv as float arrays; empty cells (td_loss before learning starts) are NaN."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames is None:
            return None
        missing = [c for c in REQUIRED_COLUMNS if c not in reader.fieldnames]
        if missing:
            fail("%s: missing column(s) %s; header is %s" % (path, ", ".join(missing), ",".join(reader.fieldnames)))
        cols = defaultdict(list)
        for lineno, row in enumerate(reader, start=2):
            for c in REQUIRED_COLUMNS:
                v = row.get(c)
                try:
                    cols[c].append(float(v) if v not in (None, "") else math.nan)
                except ValueError:
                    fail("%s:%d: column '%s': expected a number, got %r" % (path, lineno, c, v))
    if not cols["step"]:
        return None
    return {c: np.asarray(v, dtype=float) for c, v in cols.items()}


def tensorboard_smooth(values, weight):
    """TensorBoard's debiased EMA, as core::tensorboard_smooth (core/score_metrics.h) computes it.

    last = 0, n = 0; for each finite v: last = w*last + (1-w)*v, n += 1, smoothed = last/(1-w^n).
    A non-finite value is its own smoothed value and changes neither last nor n. A series whose
    values all equal the first is returned unchanged (TensorBoard's constant-series shortcut).
    """
    values = [float(v) for v in values]
    if values and all(v == values[0] for v in values):  # NaN != NaN: a NaN series takes the loop
        return np.asarray(values, dtype=float)
    out, last, n = [], 0.0, 0
    for v in values:
        if not math.isfinite(v):
            out.append(v)
            continue
        last = last * weight + (1.0 - weight) * v
        n += 1
        debias = 1.0 - weight ** n
        out.append(last / debias if debias != 0 else last)
    return np.asarray(out, dtype=float)


def first_value_ema(values, weight):
    """The trainer's EMA started at the first episode (the metrics.csv smoothed_* columns):
    s_1 = v_1, s_k = w*s_(k-1) + (1-w)*v_k. Empty cells (NaN) are skipped and stay NaN."""
    out, last = [], None
    for v in values:
        v = float(v)
        if not math.isfinite(v):
            out.append(v)
            continue
        last = v if last is None else weight * last + (1.0 - weight) * v
        out.append(last)
    return np.asarray(out, dtype=float)


def read_run_number(config_path, key):
    """(value, line) of run.<key> in a run's resolved config.yaml (as mdqn writes it: a top-level
    `run:` map, its keys indented by two spaces); (None, None) when the file or the key is absent."""
    if not os.path.exists(config_path):
        return None, None
    in_run = False
    with open(config_path) as f:
        for lineno, line in enumerate(f, start=1):
            text = line.split("#", 1)[0].rstrip()
            if not text.strip():
                continue
            if not text.startswith((" ", "\t")):
                in_run = text.strip() == "run:"
                continue
            name, _, value = text.strip().partition(":")
            if in_run and name == key and text.startswith("  ") and not text.startswith("   "):
                try:
                    return float(value), lineno
                except ValueError:
                    fail("%s:%d: run.%s: expected a number, got %r" % (config_path, lineno, key, value.strip()))
    return None, None


def read_smoothing_weight(config_path):
    """run.smoothing of a run's resolved config.yaml; DEFAULT_SMOOTHING_WEIGHT when absent."""
    w, lineno = read_run_number(config_path, "smoothing")
    if w is None:
        return DEFAULT_SMOOTHING_WEIGHT
    if not 0 <= w < 1:
        fail("%s:%d: run.smoothing: expected a number in [0, 1), got %r" % (config_path, lineno, w))
    return w


def apply_smoothing(runs, smoothing, weight):
    """Set each run's "return_curve" and "loss_curve" for the chosen smoothing; returns the weights used."""
    used = set()
    for r in runs:
        w = weight if weight is not None else r["smoothing_weight"]
        m = r["metrics"]
        if smoothing == "tensorboard":
            r["return_curve"] = tensorboard_smooth(m["episode_return"], w)
            r["loss_curve"] = tensorboard_smooth(m["td_loss"], w)
        elif weight is not None:
            r["return_curve"] = first_value_ema(m["episode_return"], w)
            r["loss_curve"] = first_value_ema(m["td_loss"], w)
        else:  # the stored columns: the default plots
            r["return_curve"] = m["smoothed_return"]
            r["loss_curve"] = m["smoothed_td_loss"]
        used.add(w)
    return sorted(used)


def smoothing_label(smoothing, weights):
    return "%s %s" % (SMOOTHING_NAMES[smoothing], "/".join("%g" % w for w in weights))


def load_runs(sweep):
    runs_dir = os.path.join(sweep, "runs")
    if not os.path.isdir(runs_dir):
        fail("%s: expected a runs/ folder, not found" % sweep)
    runs, skipped = [], []
    for name in sorted(os.listdir(runs_dir)):
        d = os.path.join(runs_dir, name)
        if not os.path.isdir(d):
            continue
        summary, metrics = os.path.join(d, "summary.json"), os.path.join(d, "metrics.csv")
        if not os.path.exists(summary) or not os.path.exists(metrics):
            skipped.append(name)
            continue
        m = read_metrics(metrics)
        if m is None:
            skipped.append(name)
            continue
        runs.append({"dir": d, "summary": read_summary(summary), "metrics": m,
                     "smoothing_weight": read_smoothing_weight(os.path.join(d, "config.yaml"))})
    if not runs:
        fail("%s: no completed run with summary.json and a non-empty metrics.csv" % runs_dir)
    if skipped:
        print("plot_curves: skipped %d incomplete run(s) (no summary.json or empty metrics.csv)" % len(skipped))
    return runs


def seed_band(curves, points, band):
    """Mean and band of several (step, value) curves on a common grid; NaNs (no loss yet) are ignored."""
    curves = [(s, v) for s, v in curves if np.isfinite(v).any()]
    if not curves:
        return None
    lo = max(s[np.isfinite(v)][0] for s, v in curves)
    hi = min(s[np.isfinite(v)][-1] for s, v in curves)
    if hi <= lo:  # the seeds share no step range: fall back to the union
        lo = min(s[np.isfinite(v)][0] for s, v in curves)
        hi = max(s[np.isfinite(v)][-1] for s, v in curves)
    grid = np.linspace(lo, hi, points)
    ys = []
    for s, v in curves:
        ok = np.isfinite(v)
        y = np.interp(grid, s[ok], v[ok], left=np.nan, right=np.nan)
        ys.append(y)
    ys = np.vstack(ys)
    # Grid points outside a seed's range are NaN; nanmean over an all-NaN column warns, harmlessly.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)
        mean = np.nanmean(ys, axis=0)
        if band == "std" and len(curves) > 1:
            sd = np.nanstd(ys, axis=0, ddof=1)
            low, high = mean - sd, mean + sd
        elif band == "minmax" and len(curves) > 1:
            low, high = np.nanmin(ys, axis=0), np.nanmax(ys, axis=0)
        else:
            low = high = None
    return grid, mean, low, high, len(curves)


def is_fixed_policy(model):
    return model == "random" or model.startswith("constant:")


def baseline_levels(runs, env):
    """Mean smoothed return of the random policy and of the best constant action on `env`, for reference lines."""
    by_policy = defaultdict(list)
    for r in runs:
        s = r["summary"]
        v = s.get("metrics", {}).get("mean_smoothed_return")
        if s["env"] == env and is_fixed_policy(s["model"]) and v is not None:
            by_policy[s["model"]].append(float(v))
    levels = []
    if "random" in by_policy:
        levels.append(("Random policy", float(np.mean(by_policy["random"])), ":"))
    constants = {m: float(np.mean(v)) for m, v in by_policy.items() if m.startswith("constant:")}
    if constants:
        best = max(constants, key=constants.get)
        levels.append(("best constant (%s)" % best.split(":", 1)[1], constants[best], "--"))
    return levels


def draw_figure(path, title, lines, band, points, levels, smoothing="ema", weights=(DEFAULT_SMOOTHING_WEIGHT,)):
    """One PNG: smoothed return (left) and smoothed TD loss (right), one line per (label, color, runs).
    The curves are each run's "return_curve" and "loss_curve" (apply_smoothing)."""
    fig, (ax_r, ax_l) = plt.subplots(1, 2, figsize=(12, 4.5))
    for label, color, rs in lines:
        for ax, col in [(ax_r, "return_curve"), (ax_l, "loss_curve")]:
            res = seed_band([(r["metrics"]["step"], r[col]) for r in rs], points, band)
            if res is None:
                continue
            grid, mean, low, high, _ = res
            line, = ax.plot(grid, mean, label=label, color=color, lw=1.6)
            if low is not None:
                ax.fill_between(grid, low, high, color=line.get_color(), alpha=0.2, lw=0)
    for text, y, style in levels:
        ax_r.axhline(y, color="dimgray", ls=style, lw=1.1, label="%s: %.2f" % (text, y))
    band_text = {"std": "band: ±1 sample std over seeds", "minmax": "band: min-max over seeds", "none": "no band"}[band]
    label = smoothing_label(smoothing, weights)
    if smoothing == "ema":  # the default labels
        ax_r.set_title("Smoothed episode return")
        ax_r.set_ylabel("return (%s)" % label)
        ax_l.set_title("Smoothed TD loss")
        ax_l.set_ylabel("TD loss (EMA)")
    else:
        ax_r.set_title("Episode return, %s" % label)
        ax_r.set_ylabel("return (%s)" % label)
        ax_l.set_title("TD loss, %s" % label)
        ax_l.set_ylabel("TD loss (%s)" % label)
    ax_r.set_xlabel("environment step")
    ax_l.set_xlabel("environment step")
    ys = [ln.get_ydata() for ln in ax_l.get_lines()]
    ys = [y for y in ys if np.isfinite(y).any()]
    if ys and all(np.nanmin(y) > 0 for y in ys):
        ax_l.set_yscale("log")  # losses span decades; a linear axis hides the late differences
    for ax in (ax_r, ax_l):
        ax.grid(alpha=0.3)
    if ax_r.get_lines():
        ax_r.legend(fontsize=8, loc="best")
    fig.suptitle("%s   (%s)" % (title, band_text), fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_curves(runs, out_dir, band, points, smoothing="ema", weights=(DEFAULT_SMOOTHING_WEIGHT,)):
    groups = defaultdict(lambda: defaultdict(list))  # (env, variant, clip) -> model -> runs
    ablations = defaultdict(lambda: defaultdict(list))  # (env, model, clip) -> variant -> runs
    for r in runs:
        s = r["summary"]
        if is_fixed_policy(s["model"]):
            continue  # fixed policies learn nothing: drawn as reference levels instead of curves
        groups[(s["env"], s["variant"], float(s["clip"]))][s["model"]].append(r)
        if s["variant"] != "no_encoder":
            ablations[(s["env"], s["model"], float(s["clip"]))][s["variant"]].append(r)
    # An encoder-removed run records the model it became (plain DQN), not the one it ablates: it joins
    # the ablations of every model that has variants at its env and clip.
    for r in runs:
        s = r["summary"]
        if s["variant"] == "no_encoder" and not is_fixed_policy(s["model"]):
            for (env, model, clip), by_variant in ablations.items():
                if env == s["env"] and clip == float(s["clip"]):
                    by_variant["no_encoder"].append(r)
    written = []
    suffix = "" if smoothing == "ema" else "__" + smoothing  # the default plots keep their names
    style = dict(smoothing=smoothing, weights=weights)
    for (env, variant, clip), by_model in sorted(groups.items()):
        lines = [("%s (n=%d)" % (display_model(m), len(by_model[m])), MODEL_COLORS.get(m), by_model[m])
                 for m in sorted(by_model, key=model_key)]
        title = "%s, %s, clip %s" % (env, VARIANT_NAMES.get(variant, variant), clip_text(clip))
        path = os.path.join(out_dir, "curves__%s__%s__clip%s%s.png" % (env.replace("/", "_"), variant, clip_text(clip), suffix))
        written.append(draw_figure(path, title, lines, band, points, baseline_levels(runs, env), **style))
    # Ablation sweeps: the variants of one model side by side (the paper's Tables 5-7).
    for (env, model, clip), by_variant in sorted(ablations.items()):
        if len(by_variant) < 2:
            continue
        order = sorted(by_variant, key=variant_key)
        lines = [("%s (n=%d)" % (VARIANT_NAMES.get(v, v), len(by_variant[v])), None, by_variant[v]) for v in order]
        title = "%s, %s ablations, clip %s" % (env, display_model(model), clip_text(clip))
        path = os.path.join(out_dir, "ablation__%s__%s__clip%s%s.png" % (env.replace("/", "_"), model, clip_text(clip), suffix))
        written.append(draw_figure(path, title, lines, band, points, baseline_levels(runs, env), **style))
    return written


def plot_summary(runs, out_dir, metric):
    by_env = defaultdict(lambda: defaultdict(list))
    for r in runs:
        s = r["summary"]
        value = s.get("metrics", {}).get(metric)
        if value is None:
            continue
        by_env[s["env"]][(s["model"], s["variant"], float(s["clip"]))].append(float(value))
    if not by_env:
        print("plot_curves: no run has metric '%s'; summary chart skipped" % metric)
        return []
    envs = sorted(by_env)
    fig, axes = plt.subplots(len(envs), 1, figsize=(max(6, 0.9 * max(len(by_env[e]) for e in envs) + 2), 4.2 * len(envs)),
                             squeeze=False)
    for ax, env in zip(axes[:, 0], envs):
        cells = sorted(by_env[env], key=lambda c: (variant_key(c[1]), model_key(c[0]), -c[2]))
        several_variants = len({c[1] for c in cells}) > 1
        for i, cell in enumerate(cells):
            vals = np.asarray(by_env[env][cell])
            mean = vals.mean()
            sd = vals.std(ddof=1) if len(vals) > 1 else 0.0
            color = MODEL_COLORS.get(cell[0], "tab:purple")
            ax.bar(i, mean, yerr=sd if len(vals) > 1 else None, color=color, alpha=0.75, capsize=3)
            ax.scatter(np.full(len(vals), i) + np.linspace(-0.15, 0.15, len(vals)), vals, s=10, color="black", zorder=3)
        labels = []
        for m, v, c in cells:
            fixed = is_fixed_policy(m)
            text = display_model(m) + ("" if fixed else "\nclip " + clip_text(c))
            if several_variants and not fixed:
                text += "\n" + VARIANT_NAMES.get(v, v)
            labels.append(text)
        ax.set_xticks(range(len(cells)))
        ax.set_xticklabels(labels, fontsize=7, rotation=30, ha="right")
        ax.set_title("%s: %s\n(mean ± sample std over seeds; dots = seeds)" % (env, metric), fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        ax.axhline(0, color="black", lw=0.6)
    fig.tight_layout()
    path = os.path.join(out_dir, "summary__%s.png" % metric)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]


def self_test(sweep=None):
    """Checks the two smoothings against hand-computed values and, given a sweep, against each run's
    metrics.csv smoothed_return column and the late/final_smoothed_return of its summary.json (which
    the C++ trainer computes with core::tensorboard_smooth). Prints 'N passed, N failed'; returns 0 or 1."""
    results = []

    def check(name, got, want, rel=1e-12):
        got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
        same_nan = np.array_equal(np.isnan(got), np.isnan(want))
        ok = got.shape == want.shape and same_nan and np.allclose(got[~np.isnan(got)], want[~np.isnan(want)],
                                                                 rtol=rel, atol=0)
        results.append(ok)
        if not ok:
            print("self-test FAILED: %s: got %s, want %s" % (name, got.tolist(), want.tolist()))

    check("tensorboard [1,2,3] w=0.9", tensorboard_smooth([1, 2, 3], 0.9), [1, 29 / 19, 561 / 271])
    check("tensorboard NaN passes through", tensorboard_smooth([1, math.nan, 2, 3], 0.9),
          [1, math.nan, 29 / 19, 561 / 271])
    check("tensorboard inf passes through", tensorboard_smooth([math.inf, 1, 2], 0.9), [math.inf, 1, 29 / 19])
    check("tensorboard constant series unchanged", tensorboard_smooth([0.1] * 7, 0.9), [0.1] * 7, rel=0)
    check("tensorboard w=0 is the raw series", tensorboard_smooth([3, -1, 4], 0.0), [3, -1, 4])
    check("tensorboard empty", tensorboard_smooth([], 0.9), [])
    check("ema [1,2,3] w=0.9", first_value_ema([1, 2, 3], 0.9), [1, 1.1, 1.29])
    check("ema skips empty cells", first_value_ema([math.nan, 2, 4], 0.5), [math.nan, 2, 3])
    runs_checked = 0
    if sweep is not None:
        for r in load_runs(sweep):
            m, s = r["metrics"], r["summary"]
            w = r["smoothing_weight"]
            where = os.path.join(r["dir"], "metrics.csv")
            # The stored column is rounded to 9 significant digits, hence the tolerance.
            check(where + ": smoothed_return column", first_value_ema(m["episode_return"], w), m["smoothed_return"],
                  rel=1e-7)
            metrics = s.get("metrics", {})
            total, _ = read_run_number(os.path.join(r["dir"], "config.yaml"), "total_steps")
            t = tensorboard_smooth(m["episode_return"], w)
            if metrics.get("final_smoothed_return") is not None:
                check(where + ": final_smoothed_return", t[-1], metrics["final_smoothed_return"], rel=1e-9)
            if metrics.get("late_smoothed_return") is not None and total is not None:
                late = m["step"] > (7 * int(total)) // 10
                check(where + ": late_smoothed_return", np.mean(t[late]), metrics["late_smoothed_return"], rel=1e-9)
            runs_checked += 1
    passed = sum(results)
    print("plot_curves self-test: %s" % ("%d runs of %s checked" % (runs_checked, sweep) if sweep else "hand values"))
    print("%d passed, %d failed" % (passed, len(results) - passed))
    return 0 if passed == len(results) else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep_dir", nargs="?", help="sweep directory holding runs/*/metrics.csv and summary.json")
    ap.add_argument("--band", choices=["std", "minmax", "none"], default="std", help="band over seeds (default std)")
    ap.add_argument("--metric", default="mean_smoothed_return", help="summary.json metric of the bar chart")
    ap.add_argument("--out", help="output folder (default SWEEP_DIR/plots)")
    ap.add_argument("--points", type=int, default=300, help="points of the common step grid (default 300)")
    ap.add_argument("--smoothing", choices=["ema", "tensorboard"], default="ema",
                    help="curve smoothing: ema (default; the metrics.csv smoothed_* columns, EMA started at the first "
                         "episode) or tensorboard (TensorBoard's debiased EMA of episode_return and td_loss); "
                         "non-default curve files get a __tensorboard suffix")
    ap.add_argument("--smoothing-weight", type=float, metavar="W",
                    help="smoothing weight in [0, 1) (default: each run's config.yaml run.smoothing, else 0.9)")
    ap.add_argument("--self-test", action="store_true",
                    help="check the smoothings against hand-computed values (and, with SWEEP_DIR, against its runs' "
                         "metrics.csv and summary.json); exit 0 if all pass, 1 otherwise")
    a = ap.parse_args()
    if a.self_test:
        sys.exit(self_test(a.sweep_dir))
    if a.sweep_dir is None:
        ap.error("the following arguments are required: sweep_dir")
    if a.points < 2:
        fail("--points: expected >= 2, got %d" % a.points)
    if a.smoothing_weight is not None and not (0 <= a.smoothing_weight < 1 and math.isfinite(a.smoothing_weight)):
        fail("--smoothing-weight: expected a number in [0, 1), got %r" % a.smoothing_weight)
    runs = load_runs(a.sweep_dir)
    weights = apply_smoothing(runs, a.smoothing, a.smoothing_weight)
    out_dir = a.out or os.path.join(a.sweep_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    written = (plot_curves(runs, out_dir, a.band, a.points, a.smoothing, weights)
               + plot_summary(runs, out_dir, a.metric))
    for p in written:
        print("wrote " + p)


if __name__ == "__main__":
    main()
