#!/usr/bin/env python3
"""No import circles inside a crate: every module's `use crate::` / `use
super::` lines (test modules aside), with names re-exported by `lib.rs` traced
to the module that defines them, must form an acyclic graph.

Usage: scripts/import-cycles.py [CRATES_DIR]  (default: crates). Exits 1 and
prints each circle found."""
import os
import re
import sys


def modules(src):
    """Module path -> source text, for every .rs file under `src`."""
    found = {}
    for dirpath, _, files in os.walk(src):
        for f in files:
            if f.endswith(".rs"):
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, src)[:-3]
                name = rel.replace("/mod", "").replace("/", "::")
                found["" if name in ("lib", "main") else name] = open(path).read()
    return found


def edges(mods):
    """Module -> the top-level sibling modules it imports."""
    lib = mods.get("", "")
    exported = {}
    for m in re.finditer(r"pub use (\w+)::\{([^}]*)\}", lib):
        for name in re.split(r"[,\s]+", m.group(2)):
            if name:
                exported[name] = m.group(1)
    for m in re.finditer(r"pub use (\w+)::(\w+);", lib):
        exported[m.group(2)] = m.group(1)
    graph = {k: set() for k in mods if k}
    for module, text in mods.items():
        if not module:
            continue
        text = re.sub(r"#\[cfg\(test\)\]\s*mod tests \{.*", "", text, flags=re.S)
        for m in re.finditer(r"use (crate|super)::([^;]*);", text):
            body = m.group(2)
            parent = module.rsplit("::", 1)[0] if "::" in module else ""
            first = body.split("::")[0].strip("{ ")
            targets = set()
            full = f"{parent}::{first}" if (m.group(1) == "super" and parent) else first
            if full in mods:
                targets.add(full)
            elif first in mods:
                targets.add(first)
            for name in re.findall(r"[A-Za-z_]\w*", body):
                if name in exported:
                    targets.add(exported[name])
            for t in targets:
                if t != module and not module.startswith(t + "::"):
                    graph[module].add(t)
    return graph


def cycles(graph):
    seen, stack, on_stack, found = set(), [], set(), []

    def visit(u):
        seen.add(u)
        stack.append(u)
        on_stack.add(u)
        for v in sorted(graph.get(u, ())):
            if v not in graph:
                continue
            if v in on_stack:
                found.append(stack[stack.index(v):] + [v])
            elif v not in seen:
                visit(v)
        stack.pop()
        on_stack.discard(u)

    for u in sorted(graph):
        if u not in seen:
            visit(u)
    return found


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "crates"
    bad = 0
    for crate in sorted(os.listdir(root)):
        src = os.path.join(root, crate, "src")
        if not os.path.isdir(src):
            continue
        for circle in cycles(edges(modules(src))):
            print(f"{crate}: import circle {' -> '.join(circle)}")
            bad += 1
    if bad:
        sys.exit(1)
    print("no import circles")


if __name__ == "__main__":
    main()
