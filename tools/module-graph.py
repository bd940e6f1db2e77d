#!/usr/bin/env python3
"""Draws the library's module layout from its imports and looks for import circles.

    python3 tools/module-graph.py [SRC_DIR] [--files]

Every `.rs` file under SRC_DIR (default `src`, the binary's `main.rs` and `cli/` left out) is a
module. An edge a -> b means a names a path into b (`use crate::b::…`, `super::b::…`, or an
inline `crate::b::…`); a path is attributed to the longest module it starts with, so naming an
item re-exported by a parent (`crate::model::Pose`) is an edge to the parent. Unit-test modules
at the end of a file (`#[cfg(test)] mod tests`) are left out: they are not part of the layout.

Prints the tree, the edges between top-level modules, and every circle (strongly connected
component of more than one module), at the top level and between files. Exits 1 if it finds a
circle, so CI can keep the layout acyclic.
"""

import os
import re
import sys
from collections import defaultdict


def module_of(root, path):
    rel = os.path.relpath(path, root)[:-3]
    parts = rel.split(os.sep)
    if parts[-1] in ("mod", "lib"):
        parts = parts[:-1]
    return "::".join(parts) if parts else "crate"


def expand(tree):
    """Expands a use tree such as `a::{b, c::{d, e}}` into full paths."""
    tree = re.sub(r"\s+", "", tree)
    depth, start = 0, None
    for i, ch in enumerate(tree):
        if ch == "{":
            if depth == 0:
                start = i
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                prefix, inner, rest = tree[:start], tree[start + 1 : i], tree[i + 1 :]
                out, part, d = [], "", 0
                for c in inner + ",":
                    if c == "," and d == 0:
                        if part:
                            out.extend(expand(prefix + part + rest))
                        part = ""
                        continue
                    d += c == "{"
                    d -= c == "}"
                    part += c
                return out
    return [tree]


def strip(text):
    cut = re.search(r"#\[cfg\(test\)\]\s*mod\s+tests", text)
    if cut:
        text = text[: cut.start()]
    text = re.sub(r"//[^\n]*", "", text)
    return text


def references(module, text):
    parts = [] if module == "crate" else module.split("::")
    children = set(re.findall(r"^\s*(?:pub(?:\([a-z]+\))?\s+)?mod\s+([a-z_0-9]+)\s*;", text, re.M))
    paths = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        paths.extend(expand(m.group(1)))
    paths.extend(re.findall(r"\b(?:crate|super)(?:::[A-Za-z_][A-Za-z0-9_]*)+", text))
    if children:
        names = "|".join(sorted(children))
        paths.extend(re.findall(r"(?<![:\w])(?:" + names + r")(?:::[A-Za-z_][A-Za-z0-9_]*)+", text))
    out = []
    for p in paths:
        segs = p.split(" as ")[0].split("::")
        if segs[0] == "crate":
            out.append(segs[1:])
        elif segs[0] == "super":
            base = list(parts)
            # A file's `super` is its parent module (for mod.rs too: its own parent).
            base = base[:-1]
            while segs and segs[0] == "super":
                segs = segs[1:]
                if segs and segs[0] == "super":
                    base = base[:-1]
            out.append(base + segs)
        elif segs[0] == "self":
            out.append(parts + segs[1:])
        elif segs[0] in children:
            out.append(parts + segs)
    return out


def sccs(nodes, edges):
    index, low, on, stack, result, counter = {}, {}, set(), [], [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                result.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return result


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    root = args[0] if args else "src"
    files = {}
    for d, _, names in os.walk(root):
        for n in names:
            path = os.path.join(d, n)
            rel = os.path.relpath(path, root)
            if not n.endswith(".rs") or rel == "main.rs" or rel.startswith("cli" + os.sep):
                continue
            files[module_of(root, path)] = path
    modules = set(files)
    edges = defaultdict(set)
    for m, path in files.items():
        with open(path, encoding="utf-8") as f:
            text = strip(f.read())
        for segs in references(m, text):
            best = None
            for k in range(len(segs), 0, -1):
                cand = "::".join(segs[:k])
                if cand in modules:
                    best = cand
                    break
            if best and best != m:
                edges[m].add(best)
    top = lambda m: m.split("::")[0]
    print("modules:")
    for m in sorted(modules):
        depth = m.count("::")
        lines = sum(1 for _ in open(files[m], encoding="utf-8"))
        print(f"  {'  ' * depth}{m.split('::')[-1]}  ({lines} lines)")
    top_edges = defaultdict(set)
    for a, bs in edges.items():
        for b in bs:
            if top(a) != top(b):
                top_edges[top(a)].add(top(b))
    print("\nimports between top-level modules (crate is lib.rs, which re-exports the API):")
    for a in sorted(top_edges):
        print(f"  {a} -> {', '.join(sorted(top_edges[a]))}")
    if "--files" in sys.argv:
        print("\nimports between files:")
        for a in sorted(edges):
            print(f"  {a} -> {', '.join(sorted(edges[a]))}")
    top_nodes = {top(m) for m in modules}
    circles = [("top level", c) for c in sccs(top_nodes, top_edges)]
    circles += [("files", c) for c in sccs(modules, edges)]
    print("\nimport circles:")
    if not circles:
        print("  none")
    for level, c in circles:
        print(f"  {level}: {' <-> '.join(c)}")
    return 1 if circles else 0


if __name__ == "__main__":
    sys.exit(main())
