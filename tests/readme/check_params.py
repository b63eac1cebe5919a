#!/usr/bin/env python3
"""Every component README's parameter table is the component's schema.

A README embeds each table between
    <!-- params: TYPE -->
    ...
    <!-- /params -->
and the table is exactly what `dockline component params TYPE` prints. Every registered
component type must have one. Usage: check_params.py DOCKLINE_BIN SOURCE_DIR [--update]
(--update rewrites the tables in place).
"""
import pathlib
import re
import subprocess
import sys

exe, src = sys.argv[1], pathlib.Path(sys.argv[2])
update = "--update" in sys.argv[3:]
block = re.compile(r"(<!-- params: (\S+) -->\n)(.*?)(<!-- /params -->)", re.S)

listing = subprocess.run([exe, "component", "list"], capture_output=True, text=True, check=True).stdout
types = [line.split()[0] for line in listing.splitlines() if line and not line.startswith(" ")]
types = [t for t in types if not t.startswith("test::")]

seen, errors = set(), []
for readme in sorted((src / "components").glob("*/README*.md")):
    text = readme.read_text()

    def table(m):
        t = m.group(2)
        seen.add(t)
        r = subprocess.run([exe, "component", "params", t], capture_output=True, text=True)
        if r.returncode != 0:
            errors.append(f"{readme.relative_to(src)}: {t}: {r.stderr.strip()}")
            return m.group(0)
        if m.group(3) != r.stdout:
            errors.append(f"{readme.relative_to(src)}: the parameter table of {t} differs from its schema"
                          f" (run tests/readme/check_params.py {exe} {src} --update)")
        return m.group(1) + r.stdout + m.group(4)

    new = block.sub(table, text)
    if update and new != text:
        readme.write_text(new)
for t in types:
    if t not in seen:
        errors.append(f"{t}: no README has its parameter table (<!-- params: {t} -->)")
if update:
    errors = [e for e in errors if "differs" not in e]
for e in errors:
    print(e)
print(f"readme params: {len(seen)} table(s), {len(errors)} problem(s)")
sys.exit(1 if errors else 0)
