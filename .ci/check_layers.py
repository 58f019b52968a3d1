#!/usr/bin/env python3
# pcl_consensus — consensus meshing for the Point Cloud Library.
# SPDX-License-Identifier: BSD-3-Clause
"""Repository hygiene for CI: the layering of docs/design.md §2 and no tracked binaries.

1. Every #include of the module's own headers goes the allowed way: a public header's
   layer comes from the table in docs/design.md §2, an internal header's (src/<layer>/) from
   its folder; a layer includes only itself and the layers it may use (ALLOWED below).
   Public headers include public headers only (they are installed; src/ is not). Front ends
   (apps/, ros/, python/, examples/) include public headers only.
2. No tracked file is binary (a NUL byte), except data that is meant to be: fuzz corpora,
   example clouds and the documentation's images.

Exit 0 when clean, 1 with one line per violation. Usage: .ci/check_layers.py [REPO]
"""
import pathlib
import re
import subprocess
import sys

ALLOWED = {
    "shared": {"shared"},
    "core": {"core", "shared"},
    "samplers": {"core", "samplers", "shared"},
    "reconstruction": {"core", "samplers", "reconstruction", "shared"},
    "tiling": {"core", "samplers", "reconstruction", "tiling", "shared"},
    "io": {"core", "io", "shared"},
    "report": {"core", "io", "report", "shared"},
    "pipeline": {"core", "samplers", "reconstruction", "tiling", "pipeline", "io",
                 "report", "shared"},
}
FRONT_ENDS = ("apps/", "ros/", "python/", "examples/")
BINARY_OK = ("fuzz/corpus/", "examples/data/", "docs/images/")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def public_layers(design: str) -> dict:
    """header name -> layer, from the rows of the §2 table."""
    layers = {}
    for line in design.splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) < 4 or cells[1] not in ALLOWED:
            continue
        for name in re.findall(r"`([a-z0-9_]+\.h)`", cells[2]):
            layers[name] = cells[1]
    return layers


def main() -> int:
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    files = subprocess.run(["git", "-C", str(repo), "ls-files", "-z"], check=True,
                           capture_output=True).stdout.decode().split("\0")
    files = [f for f in files if f]
    public = public_layers((repo / "docs/design.md").read_text(encoding="utf-8"))
    problems = []

    def layer_of(path: str):
        if path.startswith("include/pcl_consensus/"):
            return public.get(pathlib.PurePath(path).name, "?")
        parts = path.split("/")
        if parts[0] == "src" and len(parts) > 2:
            return parts[1] if parts[1] in ALLOWED else "?"
        return None  # tests, benchmarks, fuzzers: anything in-tree

    for path in files:
        if not path.endswith((".h", ".hpp", ".cpp")):
            continue
        text = (repo / path).read_text(encoding="utf-8", errors="replace")
        src_layer = layer_of(path)
        if src_layer == "?":
            problems.append(f"{path}: not in the layer table of docs/design.md §2")
            continue
        front = path.startswith(FRONT_ENDS)
        for kind, target in INCLUDE.findall(text):
            if kind == "<" and target.startswith("pcl_consensus/"):
                name = target[len("pcl_consensus/"):]
                if "/" in name:
                    problems.append(f"{path}: includes <{target}>, which is not installed")
                    continue
                dst = public.get(name)
                if dst is None:
                    problems.append(f"{path}: includes <{target}>, not a public header")
                    continue
            elif kind == '"' and re.match(r"(core|samplers|reconstruction|tiling|pipeline|io|report)/", target):
                if path.startswith("include/") or front:
                    problems.append(f'{path}: includes internal "{target}" (public code '
                                    "must include public headers only)")
                    continue
                dst = target.split("/")[0]
            else:
                continue  # system, PCL, or a file beside this one
            if src_layer is not None and dst not in ALLOWED[src_layer]:
                problems.append(f"{path} ({src_layer}) includes {target} ({dst}): "
                                "against the layering of docs/design.md §2")

    for path in files:
        if path.startswith(BINARY_OK):
            continue
        p = repo / path
        if p.is_file() and b"\0" in p.read_bytes()[:1 << 20]:
            problems.append(f"{path}: a binary file is tracked")

    for line in problems:
        print(line)
    print(f"check_layers: {len(files)} files, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
