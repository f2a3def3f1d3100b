#!/usr/bin/env python3
"""Generates malformed experiment configs and checks that mdqn rejects every one of them cleanly.

Usage: config_fuzz.py MDQN_BINARY [--work DIR] [--jobs N] [--every K] [--keep] [--list]

Cases (several hundred; deterministic, no randomness except seeded junk bytes):
  - per key of the fully resolved config (`mdqn config check highway.yaml --print`): a list or a
    mapping where a scalar belongs, a word where a number or bool belongs, NaN/inf/1e999, integers
    past int64, negative and absurd values for bounded integers, unknown enum values;
  - unknown keys in every section, an unknown section, duplicate keys, sections that are null,
    scalars or lists;
  - broken YAML (unclosed brackets and quotes, bad indentation, tabs), empty and comment-only
    files, non-mapping documents, NUL bytes, invalid UTF-8, seeded binary junk, a 17 MiB file,
    "billion laughs" aliases, 100000-deep nesting;
  - includes: self, two- and three-file cycles, missing files, a folder, /dev/zero, non-string items;
  - bad `--set` overrides, and a config file that does not exist.
Each case must make `mdqn config check` AND `mdqn train --out DIR` exit with status 2, with no signal
and no sanitizer report, print an error that names the file (with :line where the problem has a
line; for per-key cases, exactly the mutated line), and leave DIR uncreated.
Exit status: 0 when every case passed, 1 otherwise (failures listed).
"""
import argparse
import concurrent.futures as cf
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BASE = os.path.join(ROOT, "experiments", "configs", "highway.yaml")

# Keys whose values are free text (any string is valid, so "wrong enum" does not apply).
FREE_TEXT = {"run.name", "run.out_dir", "run.baseline_policy"}
# Real-valued keys whose resolved value prints like an integer ("1"): 1.5 or 1e23 may be valid there.
REAL_PRINTED_AS_INT = {"agent.tau", "agent.huber_delta", "agent.eps_start", "model.transformer.dropout"}


class Case:
    def __init__(self, name, files, main="c.yaml", line=None, sets=(), want_line=True, path=None):
        self.name = name          # short id, also the folder name
        self.files = files        # {relative name: bytes}
        self.main = main          # file given to mdqn (relative), or an absolute path
        self.line = line          # exact line the error must name (per-key cases)
        self.sets = list(sets)    # --set overrides
        self.want_line = want_line  # error must carry file:line (False: file-level problem)
        self.path = path          # key path for reporting


def leaves(text):
    """(line number, dotted path, indent, value) of every `key: value` line of a resolved config."""
    stack, out = [], []
    for no, raw in enumerate(text.splitlines(), 1):
        m = re.match(r"^( *)([A-Za-z_][A-Za-z0-9_]*):(?: (.*))?$", raw)
        if not m:
            continue
        indent, key, value = len(m.group(1)), m.group(2), m.group(3)
        while stack and stack[-1][0] >= indent:
            stack.pop()
        path = ".".join([k for _, k in stack] + [key])
        if value is None:
            stack.append((indent, key))
        else:
            out.append((no, path, indent, value))
    return out


def kind_of(value):
    if value in ("true", "false"):
        return "bool"
    if re.fullmatch(r"-?\d+", value):
        return "int"
    if re.fullmatch(r"-?[\d.]+(e[-+]?\d+)?", value):
        return "float"
    if value.startswith("["):
        return "list"
    if value.startswith("{"):
        return "map"
    return "str"


def replace_line(text, no, new_value):
    lines = text.splitlines()
    m = re.match(r"^( *[A-Za-z_][A-Za-z0-9_]*):", lines[no - 1])
    lines[no - 1] = m.group(1) + ": " + new_value
    return ("\n".join(lines) + "\n").encode()


def per_key_cases(text):
    cases = []
    for no, path, indent, value in leaves(text):
        k = kind_of(value)
        if k == "map":  # env.options: any mapping is decoded by the env, covered below
            continue
        bad = []
        if k == "list":
            bad += ["not_a_list", "[[1], [2]]", "{a: 1}"]
        else:
            bad += ["[1, 2]", "{a: 1}"]
        if k in ("int", "float"):
            bad += ["not_a_number", ".nan", ".inf", "1e999", "true"]
        if k == "int" and path not in REAL_PRINTED_AS_INT:
            bad += ["99999999999999999999999", "-9223372036854775809", "-1000000", "1.5"]
        elif k == "int":
            bad += ["-1000000"]
        if k == "bool":
            bad += ["maybe", "2"]
        if k == "str" and path not in FREE_TEXT:
            bad += ["no_such_value_42", "''"]
        for i, b in enumerate(bad):
            cases.append(Case(f"key-{path}-{i}", {"c.yaml": replace_line(text, no, b)}, line=no, path=path))
    return cases


def structural_cases(text):
    c = []
    sections = ["run", "env", "model", "replay", "agent"]
    lines = text.splitlines()

    def add(name, files, want_line=True, **kw):
        files = {k: (v.encode() if isinstance(v, str) else v) for k, v in files.items()}
        c.append(Case(name, files, want_line=want_line, **kw))

    # Unknown keys: one per section (indented under it), nested, top level, a misspelling.
    for s in sections + ["model.mamba", "model.embedding"]:
        head = s.split(".")[-1] + ":"
        idx = next(i for i, l in enumerate(lines) if l.strip() == head and
                   (len(l) - len(l.lstrip())) == 2 * s.count("."))
        ind = "  " * (s.count(".") + 1)
        new = lines[: idx + 1] + [ind + "bogus_key_x: 1"] + lines[idx + 1:]
        add(f"unknown-in-{s}", {"c.yaml": "\n".join(new) + "\n"}, line=idx + 2)
    add("unknown-section", {"c.yaml": text + "trainer:\n  lr: 1\n"}, line=len(lines) + 1)
    add("misspelled", {"c.yaml": text.replace("  total_steps:", "  totl_steps:")},
        line=next(i for i, l in enumerate(lines, 1) if "total_steps:" in l))
    add("duplicate-section", {"c.yaml": text + "run:\n  seed: 3\n"}, line=len(lines) + 1)
    add("duplicate-key", {"c.yaml": text.replace("  seed: 0\n", "  seed: 0\n  seed: 1\n", 1)},
        line=next(i for i, l in enumerate(lines, 1) if l == "  seed: 0") + 1)
    for s in sections:  # a section that is present but not a mapping
        for i, v in enumerate(["", " 5", " [1, 2]", " ~", " 'text'"]):
            add(f"section-{s}-{i}", {"c.yaml": f"{s}:{v}\n"}, line=1)
    add("options-not-map", {"c.yaml": "env:\n  options: [1]\n"}, line=2)
    add("options-unknown", {"c.yaml": "env:\n  options:\n    no_such_option: 3\n"}, line=3)
    add("env-unknown-id", {"c.yaml": "env:\n  id: NoSuchEnv-v9\n"}, line=2)
    add("complex-key", {"c.yaml": "? [a, b]\n: 1\n"}, line=1)
    # Broken YAML.
    broken = {
        "unclosed-bracket": "run:\n  seed: [1, 2\n",
        "unclosed-brace": "run: {seed: 1\n",
        "bad-indent": "run:\n  seed: 1\n   total_steps: 5\n",
        "tab-indent": "run:\n\tseed: 1\n",
        "colon-soup": "run: : :\n",
        "stray-dash": "run:\n  seed: 1\n- x\n",
        "bad-anchor": "run:\n  seed: *nope\n",
        "two-docs": "run:\n  seed: 1\n---\nrun:\n  seed: 2\n",
        "bad-escape": "run:\n  name: \"\\q\"\n",
        "trailing-bracket": "run:\n  seed: 1]\n",
    }
    for n, t in broken.items():
        add(n, {"c.yaml": t})
    # Whole-file problems (no single line to name).
    for n, t in {"empty": "", "whitespace": "  \n\n \n", "comments": "# nothing\n# here\n",
                 "doc-marker": "---\n", "doc-end": "...\n", "scalar-doc": "42\n",
                 "list-doc": "- run\n- env\n", "null-doc": "~\n"}.items():
        add(n, {"c.yaml": t}, want_line=False)
    add("nul-bytes", {"c.yaml": b"run:\n  seed: 1\x00\n"}, line=2)
    add("bad-utf8", {"c.yaml": b"run:\n  name: \xff\xfe\xfa\n"}, line=2)
    add("huge-file", {"c.yaml": b"# " + b"x" * (17 << 20) + b"\n"}, want_line=False)
    rng = random.Random(12)
    for i in range(24):
        junk = bytes(rng.randrange(256) for _ in range(rng.choice([1, 7, 64, 512, 4096])))
        if i % 2:  # half without NUL bytes, so they reach the YAML parser
            junk = junk.replace(b"\x00", b"\x01")
        add(f"junk-{i}", {"c.yaml": junk}, want_line=False)
    for i in range(8):  # junk spliced into a valid config
        b = text.encode()
        at = rng.randrange(len(b))
        add(f"splice-{i}", {"c.yaml": b[:at] + bytes(rng.randrange(1, 256) for _ in range(16)) + b[at:]},
            want_line=False)
    laughs = ["l0: &l0 [x, x, x, x, x, x, x, x, x, x]"]
    laughs += [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 10) + "]" for i in range(1, 9)]
    add("billion-laughs", {"c.yaml": "\n".join(laughs) + "\n"}, want_line=False)
    add("deep-nesting", {"c.yaml": "run: " + "[" * 100000 + "\n"}, want_line=False)
    add("deep-maps", {"c.yaml": "".join("  " * i + f"k{i}:\n" for i in range(2000))}, want_line=False)
    add("long-line", {"c.yaml": "run:\n  name: " + "n" * (1 << 20) + "\n  bogus: 1\n"}, line=3)
    # Includes.
    add("include-self", {"c.yaml": "include: c.yaml\n"}, want_line=False)
    add("include-cycle-2", {"c.yaml": "include: b.yaml\n", "b.yaml": "include: c.yaml\n"}, want_line=False)
    add("include-cycle-3", {"c.yaml": "include: b.yaml\n", "b.yaml": "include: [d.yaml]\n",
                            "d.yaml": "include: c.yaml\n"}, want_line=False)
    add("include-missing", {"c.yaml": "include: nowhere.yaml\n"}, line=1)
    add("include-missing-list", {"c.yaml": "include:\n  - nowhere.yaml\n"}, line=2)
    add("include-folder", {"c.yaml": "include: .\n"}, want_line=False)
    add("include-dev-zero", {"c.yaml": "include: /dev/zero\n"}, want_line=False)
    add("include-map", {"c.yaml": "include: {a: 1}\n"}, line=1)
    add("include-nested-list", {"c.yaml": "include: [[a.yaml]]\n"}, line=1)
    add("include-broken", {"c.yaml": "include: b.yaml\n", "b.yaml": "run: [\n"}, want_line=True)
    add("include-bad-key", {"c.yaml": "include: b.yaml\n", "b.yaml": "run:\n  bogus: 1\n"}, line=2)
    # A file that does not exist, and bad --set overrides of a valid file.
    c.append(Case("missing-file", {}, main="does-not-exist.yaml", want_line=False))
    for i, s in enumerate(["model.encoder", "=3", "nope.x=1", "agent.lr=abc", "run.seed=-4",
                           "agent=3", "model.mamba.d_state=[1]", "run.total_steps=1e999",
                           "agent.lr=", "replay.sampler=lifo"]):
        c.append(Case(f"set-{i}", {"c.yaml": text.encode()}, sets=[s], want_line=False))
    return c


def run(cmd, timeout=60):
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
        return p.returncode, p.stdout.decode("utf-8", "replace")
    except subprocess.TimeoutExpired:
        return "timeout", ""


def check(binary, case, work):
    d = os.path.join(work, case.name)
    os.makedirs(d, exist_ok=True)
    for rel, data in case.files.items():
        with open(os.path.join(d, rel), "wb") as f:
            f.write(data)
    main = case.main if os.path.isabs(case.main) else os.path.join(d, case.main)
    sets = [a for s in case.sets for a in ("--set", s)]
    out_dir = os.path.join(d, "out")
    problems = []
    for cmd in ([binary, "config", "check", main] + sets, [binary, "train", main, "--out", out_dir, "--quiet"] + sets):
        rc, text = run(cmd)
        what = cmd[1]
        if rc == "timeout":
            problems.append(f"{what}: timed out")
            continue
        if rc < 0:
            problems.append(f"{what}: killed by signal {-rc}")
        elif rc != 2:
            problems.append(f"{what}: exit {rc}, expected 2")
        if re.search(r"Sanitizer|runtime error:", text):
            problems.append(f"{what}: sanitizer report")
        if case.sets:
            if "--set" not in text and main not in text:
                problems.append(f"{what}: error names neither the --set argument nor the file")
        elif main not in text and d + os.sep not in text:  # an included file's error names that file
            problems.append(f"{what}: error does not name the config file")
        if case.line is not None and not re.search(re.escape(d + os.sep) + r"[^:\s]+:" + str(case.line) + ":", text):
            problems.append(f"{what}: error does not name line {case.line}")
        elif case.want_line and case.line is None and not re.search(r"\.yaml:\d+:", text):
            problems.append(f"{what}: error has no file:line")
        if problems and "first" not in case.__dict__:
            case.first = text[:400]
        if rc == 0:
            break  # accepted: `train` would really train; the failure is already recorded
    if os.path.exists(out_dir):
        problems.append("train created its output folder")
    return case, problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binary")
    ap.add_argument("--work", help="folder for the generated configs (default: a temp folder, removed)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--every", type=int, default=1,
                    help="check every K-th case only (for slow sanitizer builds; all are generated)")
    ap.add_argument("--keep", action="store_true", help="keep the generated configs")
    ap.add_argument("--list", action="store_true", help="only list the cases")
    a = ap.parse_args()
    text = subprocess.run([a.binary, "config", "check", BASE, "--print"], check=True,
                          stdout=subprocess.PIPE).stdout.decode()
    text = text[text.index("run:"):]  # --print may start with a status line
    text = "\n".join(l for l in text.splitlines() if not l.startswith(("ok", "highway"))) + "\n"
    cases = (per_key_cases(text) + structural_cases(text))[:: max(1, a.every)]
    if a.list:
        for c in cases:
            print(c.name)
        return 0
    work = a.work or tempfile.mkdtemp(prefix="mdqn-config-fuzz-")
    os.makedirs(work, exist_ok=True)
    failures = []
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        for case, problems in ex.map(lambda c: check(os.path.abspath(a.binary), c, work), cases):
            if problems:
                failures.append((case, problems))
    for case, problems in failures:
        print(f"FAIL {case.name}: {'; '.join(problems)}\n    output: {getattr(case, 'first', '')!r}")
    print(f"config_fuzz: {len(cases)} malformed configs, {len(cases) - len(failures)} rejected cleanly, "
          f"{len(failures)} failed")
    if not a.keep and not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
