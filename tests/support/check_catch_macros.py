#!/usr/bin/env python3
"""Fails when a test file's CHECK is not Catch's.

c10's logging header defines its own CHECK (LOG_IF(FATAL, ...)). Included after catch.hpp, it silently
replaces Catch's macro: the assertions still abort when false, but Catch neither counts nor reports
them. tests/support/catch_torch.h includes torch first so that Catch's CHECK wins; this check runs
the preprocessor on every test source of compile_commands.json that uses CHECK and reports the files
where the macro defined at the end is not Catch's.

Usage: check_catch_macros.py BUILD_DIR/compile_commands.json
"""
import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

USES_CHECK = re.compile(r"\bCHECK(_FALSE|_NOTHROW|_THROWS\w*|_THAT)?\s*\(")


def preprocessor_command(entry):
    """The entry's compile command turned into `-E -dM` (macro definitions only) of the same source."""
    args = entry["arguments"] if "arguments" in entry else shlex.split(entry["command"])
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
        elif a == "-o":
            skip = True
        elif a != "-c" and a != entry["file"]:
            out.append(a)
    return out + ["-E", "-dM", entry["file"]]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    db = Path(sys.argv[1])
    if not db.is_file():
        sys.exit(f"{db}: no such file (configure with CMAKE_EXPORT_COMPILE_COMMANDS=ON)")
    entries = [e for e in json.loads(db.read_text()) if "/tests/" in e["file"] and e["file"].endswith(".cpp")]
    checked, bad = 0, []
    for e in entries:
        if not USES_CHECK.search(Path(e["file"]).read_text()):
            continue
        r = subprocess.run(preprocessor_command(e), cwd=e["directory"], capture_output=True, text=True)
        if r.returncode != 0:
            bad.append(f"{e['file']}: the preprocessor failed:\n{r.stderr[-2000:]}")
            continue
        checked += 1
        defs = [l for l in r.stdout.splitlines() if l.startswith("#define CHECK(")]
        if not defs or "INTERNAL_CATCH" not in defs[0]:
            found = defs[0][:100] if defs else "no CHECK macro"
            bad.append(f"{e['file']}: CHECK is not Catch's ({found}); include tests/support/catch_torch.h "
                       "instead of catch2/catch.hpp")
    print(f"catch macros: {checked} test sources use CHECK, {len(bad)} wrong")
    for b in bad:
        print("  " + b)
    if checked == 0:
        sys.exit("catch macros: no test source found in " + str(db))
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
