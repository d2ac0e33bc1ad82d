#!/usr/bin/env python3
"""The floors of one Rust crate: its top-level modules (a file or a folder
under src/) in an order where every import points down.

    scripts/floors.py crates/model/src     # prints the floors; exit 1 on an upward import

An edge A -> B is a `crate::` or `super::` path in a file of module A that
names module B (the same reading of imports as ../shared/tools/rs_cycles.py,
which finds loops between files; this finds loops between the top-level
modules those files belong to). Floor 0 imports nothing of the crate; a
module's floor is one more than the highest floor it imports. A loop means
some module imports from one above it: the loop is printed and the exit
code is 1.
"""
import os
import re
import sys


def modules(src):
    m = {}
    for root, _, files in os.walk(src):
        for f in files:
            if not f.endswith(".rs"):
                continue
            p = os.path.join(root, f)
            rel = os.path.relpath(p, src)[:-3].split(os.sep)
            if rel[-1] in ("mod", "lib", "main"):
                rel = rel[:-1]
            m["::".join(rel)] = p
    return m


def refs(text, mod):
    text = re.sub(r"//.*", "", text)
    out = set()
    for grp in re.finditer(r"\bcrate::\{([^}]*)\}", text):
        for part in grp.group(1).split(","):
            out.add(part.strip().split(" as ")[0])
    for r in re.finditer(r"\bcrate::((?:[A-Za-z_]\w*)(?:::[A-Za-z_]\w*)*)", text):
        out.add(r.group(1))
    parent = mod.split("::")[:-1]
    for r in re.finditer(r"\bsuper::((?:[A-Za-z_]\w*)(?:::[A-Za-z_]\w*)*)", text):
        out.add("::".join(parent + [r.group(1)]) if parent else r.group(1))
    return out


def top(mod):
    return mod.split("::")[0]


def main(src):
    mods = modules(src)
    tops = sorted({top(m) for m in mods if m})
    edges = {t: {} for t in tops}
    for mod, path in mods.items():
        if not mod:
            continue  # lib.rs / main.rs: the root declares every module
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for r in refs(text, mod):
            parts = r.split("::")
            if parts[0] in edges and parts[0] != top(mod):
                edges[top(mod)].setdefault(parts[0], os.path.relpath(path, src))
    floor = {}
    on_path = []

    def visit(t):
        if t in floor:
            return floor[t]
        if t in on_path:
            loop = on_path[on_path.index(t):] + [t]
            raise SystemExit(
                "upward import: "
                + " -> ".join(f"{a} ({edges[a][b]})" for a, b in zip(loop, loop[1:]))
                + f" -> {t}"
            )
        on_path.append(t)
        floor[t] = 1 + max((visit(d) for d in edges[t]), default=-1)
        on_path.pop()
        return floor[t]

    try:
        for t in tops:
            visit(t)
    except SystemExit as e:
        print(f"{src}: {e}")
        return 1
    for n in range(max(floor.values()) + 1):
        names = [t for t in tops if floor[t] == n]
        print(f"floor {n:2}: {', '.join(names)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "src"))
