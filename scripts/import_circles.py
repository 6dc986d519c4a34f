#!/usr/bin/env python3
"""Finds modules that import each other in a circle.

Usage: scripts/import_circles.py [--parents] [SRC]   (default: src; the crate root is SRC/lib.rs)
Every `crate::…`, `super::…` and `self::…` path in a module (in `use` lines and inline), and
every `child::…` path to one of its own child modules, is an edge to the deepest module it names. An edge between two modules counts between the two
siblings below their closest common ancestor (core::formats::exr::read → core::source is exr → source
inside core); edges between a module and its own ancestors are the module tree, not imports,
and are not counted unless --parents is given (then a parent that names a child's item while
the child names the parent's is a circle too). Prints each circle (a strongly connected group of siblings) with one edge
of each kind as evidence, and exits 1 when there is any.
"""
import re
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from long_functions import code_only  # noqa: E402  (comments and strings blanked)

PATH = re.compile(r"\b(crate|super|self)((?:::[A-Za-z_][A-Za-z0-9_]*)+)")
USE_GROUP = re.compile(r"\buse\s+(crate|super|self)((?:::[A-Za-z_][A-Za-z0-9_]*)*)::\{([^;]*)\};", re.S)


def module_of(src, path):
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return tuple(parts)


def resolve(module, head, tail, modules):
    base = {"crate": (), "self": module, "super": module[:-1]}[head]
    names = [n for n in tail.split("::") if n]
    while names and names[0] == "super":
        base, names = base[:-1], names[1:]
    target = base
    for name in names:
        if target + (name,) in modules:
            target = target + (name,)
        else:
            break
    return target


def main(argv):
    parents = "--parents" in argv
    argv = [a for a in argv if a != "--parents"]
    src = Path(argv[0] if argv else "src")
    files = {module_of(src, p): p for p in src.rglob("*.rs")}
    modules = set(files)
    edges = defaultdict(set)  # (from module, to module) -> evidence
    for module, path in files.items():
        code = code_only(path.read_text())
        refs = [(m.group(1), m.group(2)) for m in PATH.finditer(code)]
        for g in USE_GROUP.finditer(code):
            for item in re.split(r",", g.group(3)):
                item = item.strip().split(" as ")[0].split("::{")[0]
                if item and item != "self":
                    refs.append((g.group(1), g.group(2) + "::" + item))
        # A child module named by its bare name (`render::run` in cli/mod.rs).
        for child in {m[-1] for m in modules if m[:-1] == module and m}:
            if re.search(rf"(?<![:\w]){child}::", code):
                refs.append(("self", "::" + child))
        for head, tail in refs:
            target = resolve(module, head, tail, modules)
            common = 0
            while common < min(len(module), len(target)) and module[common] == target[common]:
                common += 1
            if module == target:
                continue
            if common in (len(module), len(target)):
                if not parents:
                    continue  # an ancestor or a descendant: the module tree
                a, b = module, target
            else:
                a, b = module[: common + 1], target[: common + 1]
            edges[(a, b)].add(f"{path}: {head}{tail}")
    graph = defaultdict(set)
    for a, b in edges:
        graph[a].add(b)
    circles = [c for c in sccs(graph) if len(c) > 1]
    for circle in circles:
        print("circle:", " ↔ ".join(sorted("::".join(m) for m in circle)))
        for a in sorted(circle):
            for b in sorted(graph[a] & set(circle)):
                print(f"  {'::'.join(a)} → {'::'.join(b)}: {sorted(edges[(a, b)])[0]}")
    if not circles:
        print(f"no circles among {len(modules)} modules")
    return 1 if circles else 0


def sccs(graph):
    """Tarjan's strongly connected components."""
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]
    nodes = set(graph) | {m for vs in graph.values() for m in vs}

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
            out.append(comp)

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
