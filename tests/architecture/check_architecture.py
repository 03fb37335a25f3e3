#!/usr/bin/env python3
"""Checks that docs/architecture.md's dependency table and README.md's layout table describe the
libraries the CMake files actually build.

For every top-level folder whose CMakeLists.txt builds a library, module or program (the library
folders), the CMake files under that folder are read with comments removed, and its direct
dependencies are collected: `pdm::<lib>` targets (pdmkit libraries) and other `Namespace::Target`
targets (packages; `pybind11_add_module` counts as `pybind11`). docs/architecture.md's table row
for the folder must name exactly these, in its "may use" column (pdmkit libraries) and its
"packages" column (CMake targets). The table must have no cycle, and README.md's layout table
must list every library folder.

Usage: check_architecture.py SOURCE_DIR      exit 0 when everything agrees, 1 otherwise (with
one line per disagreement).
"""
import pathlib
import re
import sys

BUILDS_RE = re.compile(r"\b(pdm_add_library|add_executable|pybind11_add_module)\s*\(")
TARGET_RE = re.compile(r"(?<!\w)(?<!::)([A-Za-z]\w*)::(\w+)")
NOT_LIBRARY_FOLDERS = {"tests", "bench", "fuzz", "examples", "cmake", "build", "web", "tools"}


def cmake_text(path: pathlib.Path) -> str:
    """The file without comments (`#` to the end of the line, outside quoted strings)."""
    lines = []
    for line in path.read_text().splitlines():
        out, quoted = [], False
        for ch in line:
            if ch == '"':
                quoted = not quoted
            if ch == "#" and not quoted:
                break
            out.append(ch)
        lines.append("".join(out))
    return "\n".join(lines)


def library_folders(root: pathlib.Path) -> dict:
    """folder name -> (pdmkit libraries used, package targets used) from its CMake files."""
    folders = {}
    for top in sorted(p for p in root.iterdir() if p.is_dir()):
        if top.name in NOT_LIBRARY_FOLDERS or top.name.startswith("."):
            continue
        main = top / "CMakeLists.txt"
        if not main.is_file() or not BUILDS_RE.search(cmake_text(main)):
            continue
        libs, packages = set(), set()
        for cmake in sorted(top.rglob("CMakeLists.txt")) + sorted(top.rglob("*.cmake")):
            text = cmake_text(cmake)
            if "pybind11_add_module" in text:
                packages.add("pybind11")
            for namespace, name in TARGET_RE.findall(text):
                if namespace == "std":  # C++ text a CMake script writes
                    continue
                if namespace == "pdm":
                    libs.add(name)
                else:
                    packages.add(f"{namespace}::{name}")
        libs.discard(top.name)
        folders[top.name] = (libs, packages)
    return folders


def table_rows(markdown: str, first_header: str) -> list:
    """Cells of every row of the first table whose header starts with `first_header`."""
    rows, inside = [], False
    for line in markdown.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not inside:
            inside = line.lstrip().startswith("|") and cells[0] == first_header
            continue
        if not line.lstrip().startswith("|"):
            break
        if set(cells[0]) <= set("-: "):
            continue
        rows.append(cells)
    return rows


def names(cell: str) -> set:
    """The backquoted names of a cell (`—` or nothing: none)."""
    return set(re.findall(r"`([^`]+)`", cell))


def first_name(cell: str) -> str:
    found = re.findall(r"`([^`]+)`", cell)
    return found[0].rstrip("/") if found else cell.strip()


def find_cycle(graph: dict):
    state = {}

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == "open":
                return path + [node, nxt]
            if nxt not in state:
                cycle = visit(nxt, path + [node])
                if cycle:
                    return cycle
        state[node] = "done"
        return None

    for node in sorted(graph):
        if node not in state:
            cycle = visit(node, [])
            if cycle:
                return cycle
    return None


def check(root: pathlib.Path) -> list:
    problems = []
    built = library_folders(root)
    if not built:
        return [f"{root}: no library folder found (is this the source tree?)"]

    arch_path = root / "docs" / "architecture.md"
    documented = {}
    for cells in table_rows(arch_path.read_text(), "library"):
        if len(cells) != 3:
            problems.append(f"{arch_path}: row '{'|'.join(cells)}': expected 3 columns "
                            "(library | may use | packages)")
            continue
        documented[first_name(cells[0])] = (names(cells[1]), names(cells[2]))
    if not documented:
        problems.append(f"{arch_path}: no table with the header 'library | may use | packages'")

    for folder, (libs, packages) in built.items():
        if folder not in documented:
            problems.append(f"{arch_path}: no row for the library folder `{folder}`")
            continue
        doc_libs, doc_packages = documented[folder]
        for what, cmake_side, doc_side in (("may use", libs, doc_libs),
                                           ("packages", packages, doc_packages)):
            if cmake_side - doc_side:
                problems.append(f"{arch_path}: `{folder}` {what}: CMake links "
                                f"{sorted(cmake_side - doc_side)}, the table does not list them")
            if doc_side - cmake_side:
                problems.append(f"{arch_path}: `{folder}` {what}: the table lists "
                                f"{sorted(doc_side - cmake_side)}, CMake does not link them")
    for folder in sorted(set(documented) - set(built)):
        problems.append(f"{arch_path}: row `{folder}` names no library folder with a CMakeLists.txt")
    cycle = find_cycle({lib: uses for lib, (uses, _) in documented.items()})
    if cycle:
        problems.append(f"{arch_path}: the dependencies form a cycle: {' -> '.join(cycle)}")

    readme_path = root / "README.md"
    listed = {first_name(cells[0]) for cells in table_rows(readme_path.read_text(), "folder")}
    if not listed:
        problems.append(f"{readme_path}: no layout table with the header 'folder'")
    for folder in sorted(built):
        if folder not in listed:
            problems.append(f"{readme_path}: the layout table does not list `{folder}/`")
    return problems


def main() -> int:
    if len(sys.argv) != 2:
        print("usage: check_architecture.py SOURCE_DIR", file=sys.stderr)
        return 2
    problems = check(pathlib.Path(sys.argv[1]))
    for line in problems:
        print(line)
    if not problems:
        print("architecture: docs/architecture.md and README.md match the CMake link lines")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
