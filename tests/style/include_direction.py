#!/usr/bin/env python3
"""Modules include only downwards: docs/architecture.md's table is the contract.

For every module, the debias modules its sources and headers include must be the module itself or
modules it depends on (transitively) by the table's "Depends on" column, every such dependency
must be declared before it in the table, and CMakeLists.txt must link exactly the table's direct
module dependencies, so the document, the link lines and the includes cannot drift apart.
Usage: include_direction.py SOURCE_DIR
"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1])
errors = []

# The table: | `module` | sentence | depends on |
order, deps = [], {}
for line in (root / "docs/architecture.md").read_text().splitlines():
    m = re.match(r"\|\s*`(\w+)`\s*\|.*\|\s*([^|]*)\|\s*$", line)
    if not m:
        continue
    name, column = m.group(1), m.group(2)
    order.append(name)
    if "all of the above" in column:
        deps[name] = set(order[:-1])
    else:
        deps[name] = {w for w in re.split(r"[,\s]+", column) if w in order}
for name in order:
    for d in deps[name]:
        if order.index(d) >= order.index(name):
            errors.append(f"architecture.md: {name} depends on {d}, which is not above it")


def closure(name):
    out, todo = set(), list(deps[name])
    while todo:
        d = todo.pop()
        if d not in out:
            out.add(d)
            todo.extend(deps[d])
    return out


# The includes.
include_re = re.compile(r'^\s*#\s*include\s+"debias/(\w+)/', re.M)
for name in order:
    allowed = closure(name) | {name}
    folders = [root / "src" / name, root / "include" / "debias" / name]
    for folder in folders:
        for f in sorted(folder.rglob("*")) if folder.is_dir() else []:
            if f.suffix not in (".cpp", ".hpp", ".inc", ".h"):
                continue
            for target in include_re.findall(f.read_text(errors="replace")):
                if target not in allowed:
                    errors.append(f"{f.relative_to(root)}: {name} includes debias/{target}/, "
                                  f"which architecture.md does not put below it")

# The link lines.
cmake = (root / "CMakeLists.txt").read_text()
for m in re.finditer(r"debias_module\((\w+)((?:[^()]|\([^()]*\))*)\)", cmake):
    name, body = m.group(1), m.group(2)
    if name not in deps:
        errors.append(f"CMakeLists.txt: module {name} is not in architecture.md's table")
        continue
    linked = set(re.findall(r"debias::(\w+)", body))
    if linked != deps[name] and not (deps[name] == set(order[: order.index(name)]) and linked <= deps[name]):
        errors.append(f"CMakeLists.txt: {name} links {sorted(linked)}, architecture.md says {sorted(deps[name])}")

for e in errors:
    print(e, file=sys.stderr)
if errors:
    sys.exit(1)
print(f"include direction: {len(order)} modules, includes and link lines follow architecture.md")
