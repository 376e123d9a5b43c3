#!/usr/bin/env python3
"""Runs one path of docs/tutorial.md as a user would: its ```bash blocks (the set-up block at the
top, then the path's blocks) in one `bash -euo pipefail` session, from a scratch copy of the
repository root (configs/ linked, ../shared linked to the shared data) with the build's bin/ on
PATH. Exit 0 when every command succeeded, 77 (CTest SKIP_RETURN_CODE) when the path needs shared
data or models that are absent, the failing command's status otherwise.

A path starts at a marker line `<!-- tutorial: NAME needs=data,models -->` and ends at the next.
"""
import argparse
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

MARKER = re.compile(r"^<!-- tutorial: (\S+) needs=(\S*) -->\s*$")
FENCE = re.compile(r"^```(\w*)\s*$")


def parse(doc):
    """Returns (setup blocks, {name: (needs, blocks)})."""
    setup, paths, current = [], {}, None
    block, lang = None, None
    for line in doc.read_text().splitlines():
        m = MARKER.match(line)
        if m and block is None:
            current = m.group(1)
            paths[current] = ([n for n in m.group(2).split(",") if n], [])
            continue
        f = FENCE.match(line)
        if f:
            if block is None:
                block, lang = [], f.group(1)
            else:
                if lang == "bash":
                    (setup if current is None else paths[current][1]).append("\n".join(block))
                block = None
            continue
        if block is not None:
            block.append(line)
    return setup, paths


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--doc", required=True, type=pathlib.Path)
    ap.add_argument("--path", required=True)
    ap.add_argument("--bin", required=True, type=pathlib.Path)
    ap.add_argument("--source", required=True, type=pathlib.Path)
    ap.add_argument("--shared", required=True, type=pathlib.Path)
    ap.add_argument("--keep", action="store_true", help="keep the scratch folder")
    a = ap.parse_args()

    setup, paths = parse(a.doc)
    if a.path not in paths:
        print(f"{a.doc}: no tutorial path '{a.path}' (has: {', '.join(paths)})", file=sys.stderr)
        return 2
    needs, blocks = paths[a.path]
    if not blocks:
        print(f"{a.doc}: tutorial path '{a.path}' has no bash block", file=sys.stderr)
        return 2
    for need in needs:
        if not (a.shared / need).is_dir():
            print(f"SKIP: tutorial path '{a.path}' needs {a.shared / need}, which is absent")
            return 77

    scratch = pathlib.Path(tempfile.mkdtemp(prefix=f"semslam_tutorial_{a.path}_"))
    root = scratch / "repo"
    root.mkdir()
    os.symlink(a.source.resolve() / "configs", root / "configs")
    # build/bin as the tutorial names it, so `export PATH="$PWD/build/bin:$PATH"` finds the tools.
    (root / "build").mkdir()
    os.symlink(a.bin.resolve(), root / "build" / "bin")
    if a.shared.is_dir():
        os.symlink(a.shared.resolve(), scratch / "shared")
    script = "\n".join(setup + blocks)
    env = dict(os.environ)
    env.pop("SEMSLAM_DATA_DIR", None)
    env.pop("SEMSLAM_MODELS_DIR", None)
    print(f"--- tutorial path '{a.path}' in {root}\n{script}\n---", flush=True)
    rc = subprocess.run(["bash", "-euo", "pipefail", "-c", script], cwd=root, env=env).returncode
    if rc == 0 and not a.keep:
        shutil.rmtree(scratch, ignore_errors=True)
    elif rc != 0:
        print(f"tutorial path '{a.path}' failed with exit code {rc}; its files are in {root}", file=sys.stderr)
    return rc


if __name__ == "__main__":
    sys.exit(main())
