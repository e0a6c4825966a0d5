#!/usr/bin/env python3
"""No function body longer than 80 lines (issue #21): long functions are split along their ideas.

Scans every C++ source under src/, include/, bench/ and tests/ with a small brace matcher:
comments, string and character literals and preprocessor lines are blanked first, then a `{` at
namespace or class scope whose declaration since the previous `;`, `{` or `}` holds a `(` (and no
`=` before it, which would make it an initializer) opens a function; everything up to its `}`,
lambdas included, counts as the function's lines.
Usage: function_length.py SOURCE_DIR
"""
import pathlib
import re
import sys

MAX_LINES = 80
SCOPE = re.compile(r"(template\s*<.*>\s*)?(namespace|class|struct|union|enum|extern)\b", re.S)


def blank(src):
    """The source with comments, literals and preprocessor lines blanked, newlines kept."""
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
            continue
        if src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * src.count("\n", i, j))
            i = j
            continue
        raw = re.match(r'R"([^(\s]*)\(', src[i : i + 20])
        if raw and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            end = ")" + raw.group(1) + '"'
            j = src.find(end, i)
            j = n if j < 0 else j + len(end)
            out.append('""' + "\n" * src.count("\n", i, j))
            i = j
            continue
        if c == "'" and i > 0 and src[i - 1].isalnum():  # digit separator: 1'000
            out.append(c)
            i += 1
            continue
        if c in "\"'":
            j = i + 1
            while j < n and src[j] != c:
                j += 2 if src[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        if c == "#" and src[src.rfind("\n", 0, i) + 1 : i].strip() == "":
            j = i
            while True:
                k = src.find("\n", j)
                k = n if k < 0 else k
                if k > 0 and src[k - 1] == "\\":
                    j = k + 1
                    continue
                break
            out.append("\n" * src.count("\n", i, k))
            i = k
            continue
        out.append(c)
        i += 1
    return "".join(out)


def long_functions(path):
    s = blank(path.read_text(encoding="utf-8"))
    stack, start, found = [], 0, []  # stack: (is_function, line, declaration)
    in_function = lambda: any(f for f, _, _ in stack)
    for i, c in enumerate(s):
        if c == ";" and not in_function():
            start = i + 1
        elif c == "{":
            is_function, decl = False, ""
            if not in_function():
                decl = " ".join(s[start:i].split())
                is_function = "(" in decl and "=" not in decl.split("(")[0] and not SCOPE.match(decl)
                start = i + 1
            stack.append((is_function, s.count("\n", 0, i) + 1, decl))
        elif c == "}" and stack:
            is_function, line, decl = stack.pop()
            if is_function:
                lines = s.count("\n", 0, i) + 1 - line + 1
                if lines > MAX_LINES:
                    found.append((lines, line, decl))
            if not in_function():
                start = i + 1
    return found


root = pathlib.Path(sys.argv[1])
errors = []
for folder in ("src", "include", "bench", "tests"):
    for path in sorted((root / folder).rglob("*")):
        if path.suffix in (".cpp", ".hpp", ".inc", ".h") and path.is_file():
            for lines, line, decl in long_functions(path):
                errors.append(f"{path.relative_to(root)}:{line}: {lines} lines (max {MAX_LINES}): {decl[-80:]}")
for e in errors:
    print(e)
if errors:
    print(f"{len(errors)} function(s) over {MAX_LINES} lines: split them along their ideas")
    sys.exit(1)
print(f"no function over {MAX_LINES} lines")
