#!/usr/bin/env python3
"""Checks the library layering (docs/architecture.md): every `#include "rigcal/<lib>/..."` in a
library's sources and headers names a library that it declares as a dependency in its CMakeLists
(directly or through a declared dependency), and the declared graph is the architecture's.

Usage: scripts/check-layering.py [ROOT]. Exit 0 when it holds, 1 with every violation listed."""
import os
import re
import sys

# Who may use whom (DESIGN.md "Architecture"): the contract the CMake dependencies must keep.
ALLOWED = {
    "core": set(),
    "search": {"core"},
    "io": {"core"},
    "sim": {"core"},
    "pipeline": {"search", "core"},
    "bench": {"pipeline", "sim", "search", "io", "core"},
}
DIRS = {name: os.path.join("lib", name) for name in ALLOWED}
DIRS["bench"] = "bench"
INCLUDE = re.compile(r'^\s*#\s*include\s+"rigcal/([a-z_]+)/')
DEP = re.compile(r"rigcal::([a-z_]+)")


def declared(root, name):
    text = open(os.path.join(root, DIRS[name], "CMakeLists.txt")).read()
    m = re.search(r"rigcal_library\(\s*%s\b(.*?)\)" % name, text, re.S)
    if not m:
        raise SystemExit("%s/CMakeLists.txt: no rigcal_library(%s ...)" % (DIRS[name], name))
    return set(DEP.findall(m.group(1))) - {name}


def closure(graph, name):
    seen, todo = set(), list(graph[name])
    while todo:
        d = todo.pop()
        if d not in seen:
            seen.add(d)
            todo.extend(graph.get(d, ()))
    return seen


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    graph = {name: declared(root, name) for name in ALLOWED}
    problems = []
    for name, deps in graph.items():
        extra = deps - ALLOWED[name]
        if extra:
            problems.append("%s/CMakeLists.txt: %s links %s, which the architecture does not allow"
                            % (DIRS[name], name, ", ".join(sorted(extra))))
    for name in ALLOWED:
        visible = closure(graph, name) | {name}
        for dirpath, _, files in os.walk(os.path.join(root, DIRS[name])):
            for f in sorted(files):
                if not f.endswith((".h", ".cpp")):
                    continue
                path = os.path.join(dirpath, f)
                for n, line in enumerate(open(path, encoding="utf-8"), 1):
                    m = INCLUDE.match(line)
                    if m and m.group(1) not in visible:
                        problems.append("%s:%d: %s includes rigcal/%s/, which it does not link"
                                        % (os.path.relpath(path, root), n, name, m.group(1)))
    for p in problems:
        print(p)
    print("layering: %d libraries, %d violations" % (len(ALLOWED), len(problems)))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
