#!/usr/bin/env python3
# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""The user documentation says what the code does (ctest docs_check).

- README.md is at most 200 lines and holds no measurement history (dates, load figures).
- Every relative link of README.md, CONTRIBUTING.md and docs/**/*.md names a file that
  exists.
- The README's quick-start line runs as written and prints the summary the README shows
  (the same line but for the seconds).
- docs/app.md documents every option that `pcl_consensus_mesh --help` lists.
- .ci/run runs the README's test command as written.

Usage: check_docs.py REPO APP
"""
import pathlib
import re
import subprocess
import sys
import tempfile


def fail(problems, text):
    problems.append(text)


def main() -> int:
    repo, app = pathlib.Path(sys.argv[1]), sys.argv[2]
    problems = []
    readme = (repo / "README.md").read_text(encoding="utf-8")
    lines = readme.splitlines()
    if len(lines) > 200:
        fail(problems, f"README.md has {len(lines)} lines (at most 200)")
    for pattern in (r"\b20[2-9]\d-\d\d-\d\d\b", r"load average", r"quiet machine", r"callgrind"):
        for n, line in enumerate(lines, 1):
            if re.search(pattern, line):
                fail(problems, f"README.md:{n}: measurement history ({pattern}): {line.strip()}")

    docs = [repo / "README.md", repo / "CONTRIBUTING.md", repo / "CHANGELOG.md"]
    docs += sorted((repo / "docs").rglob("*.md"))
    for doc in docs:
        text = doc.read_text(encoding="utf-8")
        text = re.sub(r"```.*?```", "", text, flags=re.S)  # code blocks are not links
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+://|mailto:|#", target):
                continue
            path = (doc.parent / target.split("#")[0]).resolve()
            if not path.exists():
                fail(problems, f"{doc.relative_to(repo)}: broken link {target}")

    # The quick start: the command after the install and build steps, and its output.
    m = re.search(r"## Quick start.*?```sh\n(.*?)\n```\s*```text\n(.*?)\n```", readme, re.S)
    if not m:
        fail(problems, "README.md: no quick-start command and output block")
    else:
        command, shown = m.group(1), m.group(2).strip()
        run = command.split("&&")[-1].split()
        if run[0] != "build/apps/pcl_consensus_mesh":
            fail(problems, f"README.md: quick start ends with {run[0]}, not the app")
        else:
            with tempfile.TemporaryDirectory() as tmp:
                out = pathlib.Path(tmp) / pathlib.Path(run[2]).name
                got = subprocess.run([app, str(repo / run[1]), str(out)] + run[3:],
                                     capture_output=True, text=True)
            printed = got.stdout.strip()
            strip_time = lambda s: re.sub(r", [0-9.]+ s$", ", S s", s)
            if got.returncode != 0 or strip_time(printed) != strip_time(shown):
                fail(problems, f"README.md quick start prints {printed!r} (exit "
                               f"{got.returncode}), the README shows {shown!r}")

    # CI runs the README's test command as written (.ci/run holds it verbatim).
    m = re.search(r"whole test suite.*?```sh\n(.*?)\n```", readme, re.S)
    ci = (repo / ".ci" / "run").read_text(encoding="utf-8")
    if not m or m.group(1) not in ci.splitlines():
        fail(problems, "README.md: the test command is not a line of .ci/run")

    help_text = subprocess.run([app, "--help"], capture_output=True, text=True).stdout
    app_doc = (repo / "docs" / "app.md").read_text(encoding="utf-8")
    for option in sorted(set(re.findall(r"^\s+(--[a-z][a-z-]*)", help_text, re.M))):
        if f"`{option}" not in app_doc:
            fail(problems, f"docs/app.md does not document {option} (pcl_consensus_mesh --help)")

    for p in problems:
        print(p)
    print(f"docs_check: {len(docs)} documents, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
