#!/usr/bin/env python3
"""The command reference docs/cli.md against what `pdm` prints.

Every command `pdm --help` lists (recursively) has a section `## pdm PATH`, every section names a
command, and `pdm PATH --help` shows the section's summary as its first line and its details
below the options. Summaries fit the verb list of a 120-column terminal (the list indents them by
30 columns); detail lines are at most 100 columns.
Usage: check_help.py PDM DOCS_CLI_MD
"""
import subprocess
import sys

SUMMARY_COLUMNS = 80
DETAIL_COLUMNS = 100


def read_sections(path):
    sections, current = {}, None
    with open(path, encoding="utf-8") as f:
        for line in f.read().splitlines():
            if line.startswith("#"):
                current = line[len("## pdm "):] if line.startswith("## pdm ") else None
                if current is not None:
                    sections[current] = []
            elif current is not None:
                sections[current].append(line)
    parsed = {}
    for name, lines in sections.items():
        text = "\n".join(lines).strip("\n").split("\n")
        parsed[name] = (text[0], "\n".join(text[1:]).strip("\n"))
    return parsed


def help_text(pdm, path):
    run = subprocess.run([pdm, *path.split(), "--help"], capture_output=True, text=True,
                         timeout=30)
    if run.returncode != 0:
        raise RuntimeError(f"`pdm {path} --help` exited {run.returncode}: {run.stderr.strip()}")
    return run.stdout


def listed_subcommands(text):
    names, inside = [], False
    for line in text.splitlines():
        if line.startswith("Subcommands:"):
            inside = True
        elif inside and line.startswith("  ") and line.strip():
            names.append(line.split()[0])
        elif inside and line.strip():
            inside = False
    return names


def commands(pdm, path=""):
    text = help_text(pdm, path) if path else subprocess.run(
        [pdm, "--help"], capture_output=True, text=True, timeout=30, check=True).stdout
    found = {}
    for name in listed_subcommands(text):
        sub = f"{path} {name}".strip()
        found[sub] = help_text(pdm, sub)
        found.update(commands(pdm, sub))
    return found


def main():
    pdm, doc = sys.argv[1], sys.argv[2]
    sections = read_sections(doc)
    listed = commands(pdm)
    errors = []
    for path in sorted(set(listed) - set(sections)):
        errors.append(f"{doc}: no section '## pdm {path}'")
    for path in sorted(set(sections) - set(listed)):
        errors.append(f"{doc}: section '## pdm {path}' names no command of pdm")
    for path in sorted(set(listed) & set(sections)):
        summary, details = sections[path]
        shown = listed[path]
        if not summary or len(summary) > SUMMARY_COLUMNS:
            errors.append(f"{doc}: 'pdm {path}': summary of {len(summary)} characters, expected "
                          f"1 to {SUMMARY_COLUMNS}")
        if shown.splitlines()[0] != summary:
            errors.append(f"'pdm {path} --help' starts with '{shown.splitlines()[0]}', expected "
                          f"the summary '{summary}'")
        if details and not shown.rstrip("\n").endswith(details):
            errors.append(f"'pdm {path} --help' does not end with the section's details")
        for line in details.splitlines():
            if len(line) > DETAIL_COLUMNS:
                errors.append(f"{doc}: 'pdm {path}': a detail line of {len(line)} columns, "
                              f"expected at most {DETAIL_COLUMNS}")
    for error in errors:
        print(error)
    print(f"{len(listed)} commands, {len(sections)} sections, {len(errors)} errors")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
