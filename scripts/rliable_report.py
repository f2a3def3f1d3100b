#!/usr/bin/env python3
"""rliable report of one sweep: aggregates with bootstrap CIs, performance profiles, probability of improvement.

The statistics of Agarwal et al., "Deep Reinforcement Learning at the Edge of the Statistical
Precipice" (NeurIPS 2021), computed with the `rliable` package itself (rliable.library,
rliable.metrics, rliable.plot_utils), over the runs of one sweep. Each run contributes one score,
a metric of its runs/*/summary.json (default mean_smoothed_return). A row is (model, variant, clip),
as in `mdqn table`. For each metric it writes:

  PLOTS/rliable_aggregates__<metric>.png  IQM, median and mean per row (and the optimality gap with
                                          --normalize), 95% stratified-bootstrap CIs
                                          (library.get_interval_estimates, plot_utils.plot_interval_estimates)
  PLOTS/rliable_profiles__<metric>.png    performance profiles of the learned rows, one panel per clip:
                                          the fraction of runs scoring above tau, with 95% CI bands, tau
                                          over the range of the env's scores in the sweep
                                          (library.create_performance_profile, plot_utils.plot_performance_profiles)
  PLOTS/rliable_poi__<metric>.png         P(reference row > row) for every other row, with 95% CIs
                                          (metrics.probability_of_improvement through get_interval_estimates,
                                          plot_utils.plot_probability_of_improvement)
  TABLES/rliable__<metric>.md, .csv       the numbers of the aggregate and probability-of-improvement plots

PLOTS is SWEEP_DIR/plots (--out), TABLES is SWEEP_DIR/tables (--tables-out).

One sweep is one task (one env), so the scores need no normalisation across tasks: they stay in the
env's return units. --normalize RANDOM:TOP maps a score s to (s - RANDOM) / (TOP - RANDOM), where
RANDOM is a number or the word `random` (the sweep's random-policy mean on that metric); only then is
the optimality gap (rliable's, at gamma = 1, i.e. the TOP level) reported. The reference row is the
`reference:` of SWEEP_DIR/sweep.yaml, as for `mdqn table`, or --reference MODEL:CLIP[:VARIANT].

rliable 1.2.0 draws its bootstrap indices from NumPy's global RNG (np.random.choice) whatever
random_state it is given, so this script seeds that RNG with --seed before each row, each pair and
each profile: a row's interval does not depend on the other rows of the sweep or on --jobs.

    .venv/bin/python scripts/rliable_report.py docs/results/table2_highway \\
        --metric mean_smoothed_return --metric late_smoothed_return

Exit status: 0 on success, 2 on bad input (missing folder, no runs, unknown metric, a null score,
unknown reference row, bad option).
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import sys
from concurrent.futures import ProcessPoolExecutor

import matplotlib

matplotlib.use("Agg")  # files only; no display on servers
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from report_names import MODEL_COLORS, MODEL_NAMES, MODEL_ORDER, VARIANT_NAMES, VARIANT_ORDER  # noqa: E402

try:
    from rliable import library as rly  # noqa: E402
    from rliable import metrics as rly_metrics  # noqa: E402
    from rliable import plot_utils  # noqa: E402
except ImportError as e:  # pragma: no cover - depends on the venv
    print("rliable_report: error: cannot import rliable (%s); install scripts/requirements.txt into .venv" % e,
          file=sys.stderr)
    sys.exit(2)

# highway-env's DiscreteMetaAction indices, for readable baseline rows.
ACTION_NAMES = {"highway-fast-v0": ["LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER"]}
LINESTYLES = ["solid", "dashed", "dotted", "dashdot"]


class BadInput(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# Runs and rows


def is_baseline(model):
    return model == "random" or model.startswith("constant:")


def same_clip(a, b):
    return abs(a - b) <= 1e-9 * max(1.0, abs(a) + abs(b))


def clip_text(c):
    if c is None:
        return "-"
    return "none" if c == 0 else ("%.1f" % c if abs(round(c, 1) - c) < 1e-9 else "%g" % c)


def row_sort_key(row):
    """Learned rows first (variant, model, clip descending), then the fixed-policy baselines, as `mdqn table`."""
    model, variant, clip = row
    rank = lambda x, order: (order.index(x) if x in order else len(order), x)  # noqa: E731
    return (is_baseline(model), rank(variant, VARIANT_ORDER), rank(model, MODEL_ORDER), -(clip or 0.0))


def row_label(row, env, several_variants):
    model, variant, clip = row
    if is_baseline(model):
        if model == "random":
            return "Random policy"
        action = model.split(":", 1)[1]
        names = ACTION_NAMES.get(env, [])
        name = names[int(action)] if action.isdigit() and int(action) < len(names) else None
        return "Constant action %s%s" % (action, " (%s)" % name if name else "")
    text = MODEL_NAMES.get(model, model)
    if several_variants or variant != "full":
        text += ", " + VARIANT_NAMES.get(variant, variant)
    return text + ", clip " + clip_text(clip)


def load_runs(sweep, env_filter=None):
    if not os.path.isdir(sweep):
        raise BadInput("%s: no such folder" % sweep)
    runs_dir = os.path.join(sweep, "runs")
    if not os.path.isdir(runs_dir):
        raise BadInput("%s: expected a runs/ folder, not found" % sweep)
    paths = sorted(glob.glob(os.path.join(runs_dir, "*", "summary.json")))
    if not paths:
        raise BadInput("%s: no runs (no runs/*/summary.json; a run writes it when it completes)" % runs_dir)
    runs = []
    for path in paths:
        try:
            with open(path) as f:
                s = json.load(f)
        except (OSError, ValueError) as e:
            raise BadInput("%s: cannot read summary.json: %s" % (path, e))
        for key, typ in [("env", str), ("model", str), ("variant", str), ("clip", (int, float)), ("seed", int),
                         ("metrics", dict)]:
            if not isinstance(s.get(key), typ):
                raise BadInput("%s: key '%s': expected %s, got %r" % (path, key, getattr(typ, "__name__", "a number"),
                                                                     s.get(key)))
        s["path"] = path
        runs.append(s)
    envs = sorted({s["env"] for s in runs})
    if env_filter is not None:
        if env_filter not in envs:
            raise BadInput("--env %s: no run of that env; envs in %s: %s" % (env_filter, sweep, ", ".join(envs)))
        runs = [s for s in runs if s["env"] == env_filter]
    elif len(envs) > 1:
        raise BadInput("%s has runs of several envs (%s): one report is one env (task); pick one with --env"
                       % (sweep, ", ".join(envs)))
    return runs


def scores_of(runs, metric):
    """(env, {row: {seed: score}}, notes). A row is (model, variant, clip), clip None for baselines."""
    present = sorted({k for s in runs for k in s["metrics"]})
    if metric not in present:
        raise BadInput("unknown metric '%s': the runs' summary.json have %s" % (metric, ", ".join(present)))
    rows, paths, notes, skipped = {}, {}, [], []
    for s in runs:
        model, value = s["model"], s["metrics"].get(metric)
        if value is None and is_baseline(model):
            skipped.append(s["path"])  # a fixed policy never learns: no TD loss, as in `mdqn table`
            continue
        if metric not in s["metrics"]:
            raise BadInput("%s: metric '%s' not found; it has: %s" % (s["path"], metric, ", ".join(sorted(s["metrics"]))))
        if value is None:
            raise BadInput("%s: metric '%s' is null: the run could not compute it (e.g. no episode ended inside "
                           "the summary window)" % (s["path"], metric))
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise BadInput("%s: metric '%s': expected a finite number, got %r" % (s["path"], metric, value))
        clip = None if is_baseline(model) else float(s["clip"])
        row = (model, s["variant"], clip)
        if clip is not None:  # 0.1 may be written as 0.10000000000000001
            row = next((r for r in rows if r[:2] == row[:2] and r[2] is not None and same_clip(r[2], clip)), row)
        seeds = rows.setdefault(row, {})
        if s["seed"] in seeds:
            raise BadInput("two runs of %s with seed %d: %s and %s (remove one of them)"
                           % (":".join(map(str, row)), s["seed"], paths[(row, s["seed"])], s["path"]))
        seeds[s["seed"]] = float(value)
        paths[(row, s["seed"])] = s["path"]
    if skipped:
        notes.append("%d fixed-policy run(s) without a '%s' value left out" % (len(skipped), metric))
    if not rows:
        raise BadInput("no run has a value for metric '%s'" % metric)
    return runs[0]["env"], rows, notes


def parse_reference(text):
    parts = text.split(":")
    expected = "reference: expected MODEL:CLIP or MODEL:CLIP:VARIANT (e.g. mamba:0.5), got '%s'" % text
    if len(parts) not in (2, 3) or not parts[0] or (len(parts) == 3 and not parts[2]):
        raise BadInput(expected)
    try:
        clip = float(parts[1])
    except ValueError:
        raise BadInput(expected + " (CLIP must be a number >= 0)")
    if not math.isfinite(clip) or clip < 0:
        raise BadInput(expected + " (CLIP must be a number >= 0)")
    return parts[0], clip, parts[2] if len(parts) == 3 else "full"


def read_sweep_reference(sweep):
    """(model, clip, variant) of `reference:` in SWEEP_DIR/sweep.yaml (under `sweep:` or at the top), or None."""
    path = os.path.join(sweep, "sweep.yaml")
    if not os.path.exists(path):
        return None
    import yaml  # PyYAML, installed with ray (scripts/requirements.txt)
    try:
        with open(path) as f:
            root = yaml.safe_load(f)
    except yaml.YAMLError as e:
        raise BadInput("%s: %s" % (path, e))
    ref = None
    if isinstance(root, dict) and isinstance(root.get("sweep"), dict) and "reference" in root["sweep"]:
        ref = root["sweep"]["reference"]
    elif isinstance(root, dict) and "reference" in root:
        ref = root["reference"]
    if ref is None:
        return None
    if isinstance(ref, str):
        try:
            return parse_reference(ref)
        except BadInput as e:
            raise BadInput("%s: %s" % (path, e))
    if not isinstance(ref, dict) or "model" not in ref or "clip" not in ref:
        raise BadInput("%s: reference: expected a string MODEL:CLIP[:VARIANT] or a map {model, clip, variant}" % path)
    unknown = sorted(set(ref) - {"model", "clip", "variant"})
    if unknown:
        raise BadInput("%s: reference: unknown key '%s' (expected model, clip, variant)" % (path, unknown[0]))
    try:
        clip = float(ref["clip"])
    except (TypeError, ValueError):
        raise BadInput("%s: reference: clip: expected a number >= 0, got %r" % (path, ref["clip"]))
    return str(ref["model"]), clip, str(ref.get("variant", "full"))


def find_reference(rows, ref, labels):
    model, clip, variant = ref
    for row in rows:  # a fixed policy ignores the clip, so any CLIP names its row
        if row[0] == model and row[1] == variant and (row[2] is None or same_clip(row[2], clip)):
            return row
    raise BadInput("reference %s:%s:%s not found among the rows: %s"
                   % (model, clip_text(clip), variant,
                      ", ".join("%s:%s:%s" % (r[0], clip_text(r[2]) if r[2] is not None else "CLIP", r[1])
                                for r in sorted(rows, key=row_sort_key))))


def parse_range(text, what):
    parts = text.split(":")
    if len(parts) != 2:
        raise BadInput("%s: expected LO:HI, got '%s'" % (what, text))
    return parts


# ---------------------------------------------------------------------------------------------
# rliable computations (run in worker processes; each reseeds NumPy's global RNG)


def aggregate_func(with_gap):
    if with_gap:
        return lambda x: np.array([rly_metrics.aggregate_iqm(x), np.median(x), rly_metrics.aggregate_mean(x),
                                   rly_metrics.aggregate_optimality_gap(x, 1.0)])
    return lambda x: np.array([rly_metrics.aggregate_iqm(x), np.median(x), rly_metrics.aggregate_mean(x)])


def job(task):
    kind, name, arrays, opts = task
    np.random.seed(opts["seed"])
    if kind == "aggregate":
        point, interval = rly.get_interval_estimates({name: arrays[0]}, aggregate_func(opts["gap"]), reps=opts["reps"])
        return kind, name, np.asarray(point[name], dtype=float), np.asarray(interval[name], dtype=float)
    if kind == "poi":
        point, interval = rly.get_interval_estimates({name: [arrays[0], arrays[1]]},
                                                     rly_metrics.probability_of_improvement, reps=opts["reps"])
        return kind, name, float(np.squeeze(point[name])), np.asarray(interval[name], dtype=float).reshape(2)
    if kind == "profile":
        profile, ci = rly.create_performance_profile({name: arrays[0]}, opts["tau"], reps=opts["reps"])
        return kind, name, np.asarray(profile[name], dtype=float), np.asarray(ci[name], dtype=float)
    raise ValueError(kind)


def run_jobs(tasks, jobs):
    if jobs <= 1 or len(tasks) <= 1:
        return [job(t) for t in tasks]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(job, tasks))


# ---------------------------------------------------------------------------------------------
# Figures


def row_colors(rows):
    """Model colour for learned rows (lighter for each later clip of the same model and variant), greys
    for the fixed-policy baselines."""
    colors, groups = {}, {}
    greys = plt.get_cmap("Greys")
    baselines = [r for r in rows if is_baseline(r[0])]
    for i, row in enumerate(baselines):
        colors[row] = greys(0.35 + 0.5 * i / max(1, len(baselines) - 1))
    for row in rows:
        if not is_baseline(row[0]):
            groups.setdefault(row[:2], []).append(row)
    for (model, _), group in groups.items():
        base = matplotlib.colors.to_rgb(MODEL_COLORS.get(model, "tab:purple"))
        for i, row in enumerate(group):
            mix = 0.45 * i / max(1, len(group) - 1)  # the first clip in the full colour, the last 45% towards white
            colors[row] = tuple(c + (1 - c) * mix for c in base)
    return colors


def plot_aggregates(path, rows, labels, points, intervals, names, title, xlabel, colors):
    algorithms = [labels[r] for r in reversed(rows)]  # rliable draws the first algorithm at the bottom
    point = {labels[r]: points[r] for r in rows}
    interval = {labels[r]: intervals[r] for r in rows}
    fig, axes = plot_utils.plot_interval_estimates(
        point, interval, metric_names=names, algorithms=algorithms,
        colors={labels[r]: colors[r] for r in rows}, xlabel=xlabel, subfigure_width=4.0, row_height=0.42,
        xlabel_y_coordinate=0.11 - 0.6 / (0.42 * len(rows)), max_ticks=5)
    for ax in np.atleast_1d(axes):
        ax.tick_params(axis="x", labelsize="large")
        ax.tick_params(axis="y", labelsize="large")
        ax.title.set_fontsize("x-large")
    fig.suptitle(title, fontsize="x-large", x=0.4, y=1.0 + 0.9 / len(rows), ha="center")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_profiles(path, panels, tau, profiles, cis, labels, colors, title, xlabel, levels):
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.4), squeeze=False, sharey=True)
    for ax, (panel_title, rows) in zip(axes[0], panels):
        plot_utils.plot_performance_profiles(
            {labels[r]: profiles[r] for r in rows}, tau,
            performance_profile_cis={labels[r]: cis[r] for r in rows},
            colors={labels[r]: colors[r] for r in rows},
            linestyles={labels[r]: LINESTYLES[i % len(LINESTYLES)] for i, r in enumerate(rows)},
            ax=ax, xlabel=xlabel, ylabel=r"fraction of runs with score $> \tau$" if ax is axes[0][0] else "",
            labelsize="large", ticklabelsize="medium", wrect=5, hrect=5)
        for text, x, style in levels:
            ax.axvline(x, color="dimgray", ls=style, lw=1.1, label="%s: %.2f" % (text, x))
        ax.set_title(panel_title, fontsize="large")
        ax.set_ylim(-0.03, 1.03)
        ax.legend(fontsize="small", loc="best")
    fig.suptitle(title, fontsize="large")
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_poi(path, ref_label, others, labels, probs, cis, title, colors):
    sep = " || "
    names = ["%s%s%s: %s" % (ref_label, sep, labels[r], fmt_ci(probs[r], cis[r])) for r in reversed(others)]
    fig, ax = plt.subplots(figsize=(8.5, 0.42 * len(others) + 1.2))
    plot_utils.plot_probability_of_improvement(
        {n: probs[r] for n, r in zip(names, reversed(others))},
        {n: cis[r] for n, r in zip(names, reversed(others))},
        pair_separator=sep, ax=ax, colors=[colors[r] for r in reversed(others)],
        xticks=[0.0, 0.25, 0.5, 0.75, 1.0], xlabel="P(X > Y): probability that a run of X scores above a run of Y",
        left_ylabel="X", right_ylabel="Y", ticklabelsize="medium", labelsize="large", ylabel_x_coordinate=0.08)
    ax.axvline(0.5, color="black", ls=":", lw=1)
    ax.set_xlim(-0.02, 1.02)
    ax.set_title(title, fontsize="large", pad=22)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Report


def fmt(x, decimals=2):
    text = "%.*f" % (decimals, x)
    return text[1:] if text.startswith("-") and float(text) == 0 else text  # no "-0.00"


def fmt_ci(p, ci, decimals=2):
    return "%s [%s, %s]" % (fmt(p, decimals), fmt(ci[0], decimals), fmt(ci[1], decimals))


def decimals_for(values):
    """2 decimals for returns; more for scores of typical size below 1 (normalised scores, TD losses)."""
    typical = float(np.median(np.abs(values)))
    return 2 if typical >= 1 else 3 if typical >= 0.1 else 4


def report(args, metric, ref_spec):
    runs = load_runs(args.sweep_dir, args.env)
    env, by_row, notes = scores_of(runs, metric)
    rows = sorted(by_row, key=row_sort_key)
    several_variants = len({r[1] for r in rows if not is_baseline(r[0])}) > 1
    labels = {r: row_label(r, env, several_variants) for r in rows}
    ref_row = find_reference(rows, ref_spec, labels)
    raw = {r: np.array([by_row[r][s] for s in sorted(by_row[r])], dtype=float) for r in rows}

    normalized = args.normalize is not None
    if normalized:
        lo_text, hi_text = parse_range(args.normalize, "--normalize")

        def level(text):
            if text == "random":
                rand = [r for r in rows if r[0] == "random"]
                if not rand:
                    raise BadInput("--normalize: the sweep has no random-policy runs with '%s'" % metric)
                return float(np.concatenate([raw[r] for r in rand]).mean())
            try:
                v = float(text)
            except ValueError:
                raise BadInput("--normalize: expected RANDOM:TOP, each a number (RANDOM may be `random`), got '%s'"
                               % args.normalize)
            if not math.isfinite(v):
                raise BadInput("--normalize: expected finite numbers, got '%s'" % args.normalize)
            return v

        lo, hi = level(lo_text), level(hi_text)
        if not hi > lo:
            raise BadInput("--normalize: TOP (%g) must be above RANDOM (%g)" % (hi, lo))
        scores = {r: (v - lo) / (hi - lo) for r, v in raw.items()}
        unit = "normalised score (%s = 0, %s = 1)" % (fmt(lo, 2), fmt(hi, 2))
    else:
        scores = raw
        unit = metric
    names = ["IQM", "Median", "Mean"] + (["Optimality Gap"] if normalized else [])

    learned = [r for r in rows if not is_baseline(r[0])]
    all_scores = np.concatenate([scores[r] for r in rows])
    if args.tau:
        t_lo, t_hi = parse_range(args.tau, "--tau")
        try:
            t_lo, t_hi = float(t_lo), float(t_hi)
        except ValueError:
            raise BadInput("--tau: expected LO:HI numbers, got '%s'" % args.tau)
        if not t_hi > t_lo:
            raise BadInput("--tau: HI must be above LO, got '%s'" % args.tau)
    else:
        t_lo, t_hi = float(all_scores.min()), float(all_scores.max())
        pad = 0.02 * (t_hi - t_lo or 1.0)
        t_lo, t_hi = t_lo - pad, t_hi + pad
    tau = np.linspace(t_lo, t_hi, args.tau_points)

    opts = {"seed": args.seed, "reps": args.reps, "gap": normalized}
    tasks = [("aggregate", r, [scores[r][:, None]], opts) for r in rows]
    others = [r for r in rows if r != ref_row]
    tasks += [("poi", r, [scores[ref_row][:, None], scores[r][:, None]], opts) for r in others]
    prof_opts = {"seed": args.seed, "reps": args.profile_reps, "tau": tau}
    tasks += [("profile", r, [scores[r][:, None]], prof_opts) for r in learned]
    print("rliable_report: %s: %d rows, %d runs, %d interval estimates of %d replicates, %d profiles of %d; %d jobs"
          % (metric, len(rows), sum(len(v) for v in scores.values()), len(rows) + len(others), args.reps,
             len(learned), args.profile_reps, args.jobs), flush=True)
    results = {}
    for kind, row, a, b in run_jobs(tasks, args.jobs):
        results[(kind, row)] = (a, b)
    points = {r: results[("aggregate", r)][0] for r in rows}
    intervals = {r: results[("aggregate", r)][1] for r in rows}
    probs = {r: results[("poi", r)][0] for r in others}
    poi_cis = {r: results[("poi", r)][1] for r in others}

    os.makedirs(args.out_dir, exist_ok=True)
    os.makedirs(args.tables_dir, exist_ok=True)
    colors = row_colors(rows)
    n_text = "/".join(str(n) for n in sorted({len(scores[r]) for r in rows}))
    written = []

    path = os.path.join(args.out_dir, "rliable_aggregates__%s.png" % metric)
    plot_aggregates(path, rows, labels, points, intervals, names,
                    "%s: %s\nIQM, median, mean over seeds (n = %s per row), 95%% stratified-bootstrap CIs, %d reps"
                    % (env, metric, n_text, args.reps), unit, colors)
    written.append(path)

    panels = []
    for clip in sorted({r[2] for r in learned}, reverse=True):
        panels.append(("clip %s" % clip_text(clip), [r for r in learned if same_clip(r[2], clip)]))
    levels = []
    base_means = {r: float(scores[r].mean()) for r in rows if is_baseline(r[0])}
    for r, v in base_means.items():
        if r[0] == "random":
            levels.append(("Random policy", v, ":"))
    constants = {r: v for r, v in base_means.items() if r[0].startswith("constant:")}
    if constants:
        best = max(constants, key=constants.get)
        levels.append(("best constant (%s)" % best[0].split(":", 1)[1], constants[best], "--"))
    levels = [lv for lv in levels if t_lo <= lv[1] <= t_hi]
    if panels:
        path = os.path.join(args.out_dir, "rliable_profiles__%s.png" % metric)
        plot_profiles(path, panels, tau, {r: results[("profile", r)][0] for r in learned},
                      {r: results[("profile", r)][1] for r in learned}, {r: labels[r].rsplit(", clip", 1)[0]
                                                                         for r in learned},
                      colors, "%s: %s, performance profiles (score distributions) of the learned rows%s"
                              "95%% CIs (%d reps)" % (env, metric, ", " if len(panels) >= 3 else "\n",
                                                      args.profile_reps),
                      r"score threshold $\tau$ (%s)" % unit, levels)
        written.append(path)

    path = os.path.join(args.out_dir, "rliable_poi__%s.png" % metric)
    plot_poi(path, labels[ref_row], others, labels, probs, poi_cis,
             "%s: %s, probability of improvement of the reference row\n95%% stratified-bootstrap CIs, %d reps"
             % (env, metric, args.reps), colors)
    written.append(path)

    # Tables.
    norm_text = ("normalised as (score - %s) / (%s - %s) (--normalize %s)" % (fmt(lo, 4), fmt(hi, 4), fmt(lo, 4), args.normalize)
                 if normalized else "not normalised (one env, so one task: no normalisation across tasks is needed)")
    md = ["## %s: %s (rliable)" % (env, metric), "",
          "Scores: summary.json `%s`, one per run; %s. Reference row: %s." % (metric, norm_text, labels[ref_row]), "",
          "### Aggregates", "",
          "| Row | n | " + " | ".join("%s [95%% CI]" % n for n in names) + " |",
          "| --- | ---: | " + " | ".join("---:" for _ in names) + " |"]
    dec = decimals_for(all_scores)
    for r in rows:
        cells = [fmt_ci(points[r][i], intervals[r][:, i], dec) for i in range(len(names))]
        md.append("| %s%s | %d | %s |" % (labels[r], " (reference)" if r == ref_row else "", len(scores[r]),
                                         " | ".join(cells)))
    md += ["", "### Probability of improvement", "",
           "P(X > Y) = P(a run of X scores above a run of Y), ties counting one half (rliable's Mann-Whitney U "
           "statistic / (n_X n_Y)); X is the reference row, %s." % labels[ref_row], "",
           "| Y | n | P(X > Y) [95% CI] |", "| --- | ---: | ---: |"]
    for r in others:
        md.append("| %s | %d | %s |" % (labels[r], len(scores[r]), fmt_ci(probs[r], poi_cis[r])))
    md += ["", ("rliable %s (library.get_interval_estimates, percentile method, stratified bootstrap over the seeds "
           "of each row, %d replicates, NumPy global seed %d set before each row and pair). IQM: "
           "rliable.metrics.aggregate_iqm (25%% trimmed mean). Median: the median of the row's runs (with one task, "
           "rliable.metrics.aggregate_median, a median over per-task means, would equal the mean). Mean: "
           "rliable.metrics.aggregate_mean.%s Performance profiles: library.create_performance_profile, %d "
           "thresholds over [%s, %s], %d replicates. %s"
           % (rliable_version(), args.reps, args.seed,
              " Optimality gap: rliable.metrics.aggregate_optimality_gap at gamma = 1 (the TOP level)."
              if normalized else "",
              args.tau_points, fmt(t_lo, dec), fmt(t_hi, dec), args.profile_reps, " ".join(notes))).rstrip(), ""]
    path = os.path.join(args.tables_dir, "rliable__%s.md" % metric)
    write_atomic(path, "\n".join(md))
    written.append(path)

    path = os.path.join(args.tables_dir, "rliable__%s.csv" % metric)
    lines = []
    header = ["metric", "env", "model", "variant", "clip", "n", "statistic", "x", "estimate", "ci_low", "ci_high",
              "reps", "seed", "normalized", "is_reference"]
    keys = ["iqm", "median", "mean", "optimality_gap"]
    for r in rows:
        for i in range(len(names)):
            lines.append([metric, env, r[0], r[1], clip_text(r[2]) if r[2] is not None else "-", len(scores[r]),
                          keys[i], "", repr(float(points[r][i])), repr(float(intervals[r][0, i])),
                          repr(float(intervals[r][1, i])), args.reps, args.seed, args.normalize or "", int(r == ref_row)])
    ref_name = "%s:%s:%s" % (ref_row[0], clip_text(ref_row[2]), ref_row[1])
    for r in others:
        lines.append([metric, env, r[0], r[1], clip_text(r[2]) if r[2] is not None else "-", len(scores[r]),
                      "probability_of_improvement", ref_name, repr(probs[r]), repr(float(poi_cis[r][0])),
                      repr(float(poi_cis[r][1])), args.reps, args.seed, args.normalize or "", 0])
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(lines)
    os.replace(tmp, path)
    written.append(path)
    for note in notes:
        print("rliable_report: " + note)
    return written


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def rliable_version():
    try:
        from importlib.metadata import version
        return version("rliable")
    except Exception:  # pragma: no cover
        return "(unknown version)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep_dir", help="sweep folder holding runs/*/summary.json (and sweep.yaml)")
    ap.add_argument("--metric", action="append",
                    help="summary.json metric to score runs by (repeatable; default mean_smoothed_return)")
    ap.add_argument("--reference", help="reference row MODEL:CLIP[:VARIANT] of the probability of improvement "
                                        "(default: `reference:` of SWEEP_DIR/sweep.yaml; variant defaults to full)")
    ap.add_argument("--normalize", metavar="RANDOM:TOP",
                    help="report (score - RANDOM) / (TOP - RANDOM) and the optimality gap; RANDOM may be `random` "
                         "(the sweep's random-policy mean)")
    ap.add_argument("--reps", type=int, default=50000,
                    help="bootstrap replicates of the interval estimates (default 50000, rliable's default)")
    ap.add_argument("--profile-reps", type=int, default=2000,
                    help="bootstrap replicates of the performance-profile bands (default 2000, rliable's default)")
    ap.add_argument("--seed", type=int, default=0, help="NumPy seed set before each bootstrap (default 0)")
    ap.add_argument("--tau", metavar="LO:HI", help="threshold range of the performance profiles (default: the "
                                                  "range of every score of the env in the sweep, baselines included)")
    ap.add_argument("--tau-points", type=int, default=201, help="thresholds of the performance profiles (default 201)")
    ap.add_argument("--env", help="the env to report, when the sweep has several")
    ap.add_argument("--out", dest="out_dir", help="folder of the PNGs (default SWEEP_DIR/plots)")
    ap.add_argument("--tables-out", dest="tables_dir", help="folder of the .md and .csv tables (default SWEEP_DIR/tables)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: all cores)")
    a = ap.parse_args()
    try:
        for name, value, low in [("--reps", a.reps, 1), ("--profile-reps", a.profile_reps, 1),
                                 ("--tau-points", a.tau_points, 2), ("--jobs", a.jobs, 1), ("--seed", a.seed, 0)]:
            if value < low:
                raise BadInput("%s: expected an integer >= %d, got %d" % (name, low, value))
        if a.seed >= 2 ** 32:
            raise BadInput("--seed: expected an integer below 2^32, got %d" % a.seed)
        metrics = a.metric or ["mean_smoothed_return"]
        for m in metrics:
            if not re.fullmatch(r"[A-Za-z0-9_.-]+", m):
                raise BadInput("--metric: expected a summary.json metric key such as mean_smoothed_return, got '%s'" % m)
        load_runs(a.sweep_dir, a.env)  # the folder, its runs and their envs, before anything else
        if a.reference:
            ref = parse_reference(a.reference)
        else:
            ref = read_sweep_reference(a.sweep_dir)
            if ref is None:
                raise BadInput("no reference row: %s has no `reference:` entry (e.g. `reference: {model: mamba, "
                               "clip: 0.5}`); add one or pass --reference MODEL:CLIP[:VARIANT]"
                               % os.path.join(a.sweep_dir, "sweep.yaml"))
        a.out_dir = a.out_dir or os.path.join(a.sweep_dir, "plots")
        a.tables_dir = a.tables_dir or os.path.join(a.sweep_dir, "tables")
        for m in metrics:
            for p in report(a, m, ref):
                print("wrote " + p)
    except BadInput as e:
        print("rliable_report: error: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
