#!/usr/bin/env python3
"""Compile time of translation units, one at a time, without the compiler cache.

  python3 bench/compile_times.py build identification/src/

runs each compile command of build/compile_commands.json whose file contains one of the given
substrings (the object goes to a temporary file, the build's own is untouched) with
CCACHE_DISABLE=1 and prints its wall and user CPU time and the 1-minute load average at its start.
On a shared machine the user CPU time is the figure to compare: the wall time follows the load.
"""
import json
import os
import resource
import subprocess
import sys
import tempfile
import time


def main():
    if len(sys.argv) < 3:
        sys.exit("usage: compile_times.py BUILD_DIR PATTERN...")
    build, patterns = sys.argv[1], sys.argv[2:]
    commands = json.load(open(os.path.join(build, "compile_commands.json")))
    root = os.path.dirname(os.path.abspath(build))
    with tempfile.TemporaryDirectory() as tmp:
        for c in commands:
            if not any(p in c["file"] for p in patterns):
                continue
            parts = c["command"].split()
            parts[parts.index("-o") + 1] = os.path.join(tmp, "tu.o")
            if os.path.basename(parts[0]) == "ccache":
                parts = parts[1:]
            load = os.getloadavg()[0]
            before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
            start = time.time()
            subprocess.run(parts, cwd=c["directory"], check=True, env=dict(os.environ, CCACHE_DISABLE="1"))
            wall = time.time() - start
            user = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before
            print("%-56s wall %6.1f s  user %6.1f s  load %.2f" % (os.path.relpath(c["file"], root), wall, user, load),
                  flush=True)


if __name__ == "__main__":
    main()
