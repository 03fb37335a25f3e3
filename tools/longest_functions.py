#!/usr/bin/env python3
"""Lists the longest function bodies in pdmkit's library and program code (not tests, benches or
fuzz targets), longest first, as `lines  file:line  name`.

A function is a brace block at namespace or class level whose head ends with a parameter list
(plus qualifiers such as const, noexcept, override or a trailing return type); its length runs
from the first line of its head to its closing brace. Lambdas and nested blocks count toward the
function that holds them. Comments, string literals and preprocessor lines are ignored. This is a
lexical scan, not a parser: good enough to rank functions, not a compiler.

Usage: tools/longest_functions.py [--top N] [--over LINES] [--fail-over LINES] [paths...]
  --top N          print the N longest (default 20)
  --over LINES     print every function longer than LINES instead
  --fail-over L    exit 1 when any function is longer than L lines
  paths            folders or files (default: every top-level library folder and cli/)
"""
import argparse
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXCLUDED_TOP = {"tests", "bench", "fuzz", "build", "web", "examples", "python"}
SUFFIXES = {".cpp", ".cc", ".h", ".hpp"}
CONTROL = {"if", "for", "while", "switch", "catch", "do", "else", "try", "return"}
SCOPE_RE = re.compile(r"\b(namespace|class|struct|union|enum)\b|\bextern\s*\"\"")
QUALIFIER_TAIL_RE = re.compile(
    r"\)\s*(const|noexcept(\s*\([^)]*\))?|override|final|mutable|&&?|\s)*(->\s*[\w:<>,\s*&]+)?$")


def strip_code(text):
    """Blanks comments, string/char literals and preprocessor lines, keeping every newline."""
    out = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start and c == "#":
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append("\n")
                    i += 2
                    continue
                i += 1
            continue
        if c == "/" and text.startswith("//", i):
            while i < n and text[i] != "\n":
                i += 1
            continue
        if c == "/" and text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
            continue
        raw = re.match(r'R"([^(\s]*)\(', text[i:i + 20]) if c == "R" else None
        if raw:
            close = text.find(")" + raw.group(1) + '"', i)
            end = n if close < 0 else close + len(raw.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
            continue
        if c in "\"'" and not (c == "'" and i > 0 and text[i - 1].isalnum()):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        if c == "\n":
            at_line_start = True
        elif not c.isspace():
            at_line_start = False
        i += 1
    return "".join(out)


def function_name(head):
    """The qualified name before the parameter list, e.g. `Foo::run` or `operator==`."""
    op = re.search(r"([\w:~]*operator\s*(\(\)|[^\s(]+))\s*\(", head)
    if op:
        return op.group(1)
    depth = 0
    for k, ch in enumerate(head):
        if ch == "(":
            if depth == 0:
                m = re.search(r"([\w:~<>]+)\s*$", head[:k])
                return m.group(1) if m else "?"
            depth += 1
        elif ch == ")":
            depth -= 1
    return "?"


def is_function_head(head):
    h = head.strip()
    if not h or ")" not in h:
        return False
    first = re.match(r"[\w]+", h)
    if first and first.group(0) in CONTROL:
        return False
    if "operator" not in h:
        before_paren = h.split("(", 1)[0]
        if "=" in before_paren or "[" in before_paren:
            return False  # a variable initialiser or a lambda
    if re.search(r"\)\s*:\s*[\w:]+\s*[({]", h):
        return True  # a constructor with an initialiser list
    return bool(QUALIFIER_TAIL_RE.search(h))


def functions_in(path):
    code = strip_code(path.read_text(encoding="utf-8", errors="replace"))
    stack = []  # kinds of the open braces: scope, function, block
    head_start = 0
    line = 1
    head_line = None
    results = []
    for k, ch in enumerate(code):
        if ch == "\n":
            line += 1
            continue
        if head_line is None and not ch.isspace() and ch not in "{};":
            head_line = line
        if ch in ";}":
            if ch == "}" and stack:
                kind, start_line, name = stack.pop()
                if kind == "function":
                    results.append((line - start_line + 1, start_line, name))
            head_start, head_line = k + 1, None
        elif ch == "{":
            head = code[head_start:k]
            at_scope_level = all(kind == "scope" for kind, _, _ in stack)
            if not at_scope_level:
                kind = "block"
            elif SCOPE_RE.search(head) and "(" not in head.split("{")[0].split(":")[0]:
                kind = "scope"
            elif is_function_head(head):
                kind = "function"
            else:
                kind = "block"
            stack.append((kind, head_line or line, function_name(head) if kind == "function" else ""))
            head_start, head_line = k + 1, None
    return results


def source_files(paths):
    if not paths:
        for top in sorted(ROOT.iterdir()):
            if top.is_dir() and top.name not in EXCLUDED_TOP and not top.name.startswith("."):
                yield from sorted(p for p in top.rglob("*") if p.suffix in SUFFIXES)
        return
    for p in map(pathlib.Path, paths):
        if p.is_dir():
            yield from sorted(q for q in p.rglob("*") if q.suffix in SUFFIXES)
        else:
            yield p


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--top", type=int, default=20)
    ap.add_argument("--over", type=int)
    ap.add_argument("--fail-over", type=int)
    ap.add_argument("paths", nargs="*")
    args = ap.parse_args()
    rows = []
    for path in source_files(args.paths):
        rel = path.resolve().relative_to(ROOT) if path.resolve().is_relative_to(ROOT) else path
        rows += [(n, f"{rel}:{start}", name) for n, start, name in functions_in(path)]
    rows.sort(key=lambda r: (-r[0], r[1]))
    shown = [r for r in rows if r[0] > args.over] if args.over is not None else rows[: args.top]
    for n, where, name in shown:
        print(f"{n:5d}  {where}  {name}")
    over = [r for r in rows if args.fail_over is not None and r[0] > args.fail_over]
    print(f"# {len(rows)} functions scanned; {sum(r[0] > 60 for r in rows)} longer than 60 lines",
          file=sys.stderr)
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
