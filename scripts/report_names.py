"""Names, order and colours the report scripts share (plot_curves.py, rliable_report.py,
paper_comparison.py).

Encoder kinds come from scripts/encoder_kinds.json, which is `mdqn config encoders --json` (the
encoder registry, models/encoders/kinds.def); scripts/test.sh fails when the two differ, so a new
encoder needs no edit here.
"""
import json
import os

_HERE = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(_HERE, "encoder_kinds.json")) as _f:
    _KINDS = json.load(_f)["encoders"]

# The tables' order (experiments/tables/result_table.cpp takes it from the same registry).
MODEL_ORDER = [k["name"] for k in _KINDS]
MODEL_NAMES = dict({k["name"]: k["display_name"] for k in _KINDS}, random="Random policy")
# One fixed colour per model across every figure of a sweep.
MODEL_COLORS = dict({k["name"]: k["plot_color"] for k in _KINDS}, random="tab:gray")
VARIANT_NAMES = {"full": "Full Model", "no_per": "No PER", "no_encoder": "Encoder Removed",
                 "last_state": "Last-State Buffer"}
VARIANT_ORDER = ["full", "no_per", "last_state", "no_encoder"]
