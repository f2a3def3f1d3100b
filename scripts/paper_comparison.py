#!/usr/bin/env python3
"""Our result table beside the paper's, row for row, under the three per-run score metrics.

Reads the tables `mdqn table` wrote into SWEEP_DIR/tables/<metric>.csv (run it first with
--metric mean_smoothed_return --metric late_smoothed_return --metric final_smoothed_return) and the
paper's printed numbers from docs/results/paper_tables.csv, and prints one Markdown table: per row
(model, variant, clip) our Mean ± Std, IQM [95% CI] and Welch t, p against the sweep's reference row
under (a) the window mean, (b) the late-window mean and (c) the final smoothed value, then the
paper's Mean ± Std and t, p. Fixed-policy baselines come last (the paper has none). With the sweep's
expected_runs.txt, the rows are the sweep's grid (cells without results say "not run") and paper
rows outside it are left out.

It also recomputes the paper's Welch t from the paper's own means and stds (n = 5 per row). Where
that differs from the printed t by more than 5% (plus 0.05), the row is marked with a dagger: the
paper's table is not consistent with itself there, so its t and p cannot be taken at face value.

    .venv/bin/python scripts/paper_comparison.py docs/results/table7_ablation_highway \\
        --table table7_ablation_highway --out docs/results/table7_ablation_highway/paper_comparison.md

Exit status: 0 on success, 2 on bad input (missing tables, unknown table name).
"""
import argparse
import csv
import math
import os
import sys

from scipy import stats
from report_names import MODEL_NAMES, MODEL_ORDER, VARIANT_NAMES, VARIANT_ORDER

METRICS = [("mean_smoothed_return", "(a) window mean"),
           ("late_smoothed_return", "(b) last 30%"),
           ("final_smoothed_return", "(c) final")]
PAPER_CSV = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "results", "paper_tables.csv")


class BadInput(Exception):
    pass


def is_baseline(model):
    return model == "random" or model.startswith("constant")


def key(model, variant, clip):
    # An encoder-removed run records the model it became (plain DQN); the paper lists it under the
    # model it ablates. Either way it is the one encoder-removed row of its clip.
    if variant == "no_encoder":
        model = "no_encoder"
    return (model, variant, "-" if is_baseline(model) else f"{float(clip):g}")


def row_name(model, variant, clip):
    if model == "no_encoder":
        return "Mamba-DQN → DQN"
    if is_baseline(model):
        return MODEL_NAMES.get(model, model.replace("constant:", "Constant action "))
    return MODEL_NAMES.get(model, model)


def num(text):
    return float(text) if text not in ("", None) else None


def read_ours(sweep, metric):
    path = os.path.join(sweep, "tables", f"{metric}.csv")
    if not os.path.exists(path):
        raise BadInput(f"{path} is missing: run `mdqn table {sweep} --metric {metric}` first")
    with open(path) as f:
        return {key(r["model"], r["variant"], r["clip"]): r for r in csv.DictReader(f)}


def read_paper(table, path=PAPER_CSV):
    with open(path) as f:
        rows = [r for r in csv.DictReader(line for line in f if not line.startswith("#"))]
    known = sorted({r["table"] for r in rows})
    picked = {key(r["model"], r["variant"], r["clip"]): r for r in rows if r["table"] == table}
    if not picked:
        raise BadInput(f"--table {table}: not in {path}; it has: {', '.join(known)}")
    return picked


def read_grid(sweep):
    """The (model, variant, clip) cells of the sweep's full grid from expected_runs.txt (names
    <env>__<model>__<variant>__clip<c>__seed<s>), or None for a sweep folder without it."""
    path = os.path.join(sweep, "expected_runs.txt")
    if not os.path.exists(path):
        return None
    cells = set()
    with open(path) as f:
        for name in f.read().split():
            parts = name.split("__")
            if len(parts) != 5 or not parts[3].startswith("clip"):
                raise BadInput(f"{path}: '{name}' is not a run name <env>__<model>__<variant>__clip<c>__seed<s>")
            cells.add(key(parts[1].replace("constant-", "constant:"), parts[2], parts[3][4:]))
    return cells


def show_clip(clip):
    """"1.0", "0.5" as the paper prints them; "-" for baselines."""
    if clip == "-":
        return clip
    return f"{float(clip):.1f}" if float(clip) == round(float(clip), 1) else clip


def order(k):
    model, variant, clip = k
    base = is_baseline(model)
    m = MODEL_ORDER.index(model) if model in MODEL_ORDER else len(MODEL_ORDER)
    v = VARIANT_ORDER.index(variant) if variant in VARIANT_ORDER else len(VARIANT_ORDER)
    return (base, v, m, model, -float(clip) if clip != "-" else 0.0)


def fmt(x, digits=2):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return f"{x:.{digits}f}"


def fmt_p(p):
    if p is None:
        return ""
    return "< 1e-4" if p < 1e-4 else (f"{p:.2g}" if p < 0.01 else f"{p:.2f}")


def ours_cells(r):
    if r is None:
        return ["not run", "", ""]
    mean, std = num(r["mean"]), num(r["std"])
    iqm, lo, hi = num(r["iqm"]), num(r["iqm_ci_low"]), num(r["iqm_ci_high"])
    if r["is_reference"] == "1":
        test = "(reference)"
    elif r["t_stat"] in ("", None):
        test = ""
    else:
        test = f"{float(r['t_stat']):.2f}, {fmt_p(float(r['p_value']))}"
    return [f"{fmt(mean)} ± {fmt(std)}", f"{fmt(iqm)} [{fmt(lo)}, {fmt(hi)}]", test]


def paper_cells(p, ref):
    if p is None:
        return ["not in the paper", "", False]
    mean, std = num(p["mean"]), num(p["std"])
    if mean is None:
        return ["– (dash)", "", False]
    t, pv = num(p["t"]), num(p["p"])
    if t is None:
        return [f"{fmt(mean)} ± {fmt(std)}", "(reference)" if p is ref else "", False]
    dagger = False
    if ref is not None and num(ref["mean"]) is not None:
        re_t = stats.ttest_ind_from_stats(mean, std, 5, num(ref["mean"]), num(ref["std"]), 5, equal_var=False)[0]
        dagger = abs(re_t - t) > 0.05 * abs(t) + 0.05
    return [f"{fmt(mean)} ± {fmt(std)}", f"{t:.2f}, {fmt_p(pv)}" + (" †" if dagger else ""), dagger]


def comparison(sweep, table):
    ours = {m: read_ours(sweep, m) for m, _ in METRICS}
    paper = read_paper(table)
    ref = next((r for r in paper.values() if num(r["mean"]) is not None and num(r["t"]) is None), None)
    grid = read_grid(sweep)
    # Paper rows outside the sweep's grid are left out; grid rows without results show "not run".
    keys = sorted((set(paper) if grid is None else set(paper) & grid | grid) |
                  set().union(*[set(o) for o in ours.values()]), key=order)
    several_variants = len({k[1] for k in keys}) > 1
    head = ["Model"] + (["Variant"] if several_variants else []) + ["Clip"]
    for _, label in METRICS:
        head += [f"{label}: Mean ± Std", "IQM [95% CI]", "t, p"]
    head += ["paper: Mean ± Std", "paper: t, p"]
    lines = ["| " + " | ".join(head) + " |", "| " + " | ".join(["---"] * 1 + ["---"] * several_variants +
                                                               ["---:"] * (len(head) - 1 - several_variants)) + " |"]
    ours_ref = next((k for k, r in ours[METRICS[0][0]].items() if r["is_reference"] == "1"), None)
    paper_ref = next((k for k, r in paper.items() if r is ref), None)

    def describe(k):
        return "none" if k is None else f"{row_name(*k)}, {VARIANT_NAMES.get(k[1], k[1])}, clip {show_clip(k[2])}"

    lines = [f"t, p: Welch tests, ours against {describe(ours_ref)}; the paper's against {describe(paper_ref)}.",
             ""] + lines
    daggers = 0
    for k in keys:
        model, variant, clip = k
        shown_clip = show_clip(clip)
        cells = [row_name(model, variant, clip)] + ([VARIANT_NAMES.get(variant, variant)] if several_variants else []) + [shown_clip]
        for m, _ in METRICS:
            cells += ours_cells(ours[m].get(k))
        pc = paper_cells(paper.get(k), ref)
        daggers += pc[2]
        cells += pc[:2]
        lines.append("| " + " | ".join(cells) + " |")
    if daggers:
        lines.append("")
        lines.append("† The paper's printed t differs from the Welch t of its own means and stds (n = 5 each) by "
                     "more than 5%.")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sweep", help="sweep folder with tables/<metric>.csv from `mdqn table`")
    ap.add_argument("--table", required=True, help="the paper's table, as named in docs/results/paper_tables.csv")
    ap.add_argument("--out", help="write the Markdown here (default: stdout)")
    args = ap.parse_args()
    try:
        text = comparison(args.sweep, args.table)
    except BadInput as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.out:
        tmp = args.out + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, args.out)
        print(f"wrote {args.out}")
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
