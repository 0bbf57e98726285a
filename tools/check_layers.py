#!/usr/bin/env python3
"""Check that the Rust crates' source files form layers: no import cycle, no huge file.

Reads every ``.rs`` file under ``crates/grasp_core/src`` and ``crates/grasp_py/src``
and builds, per crate, the graph "file A names an item of file B". A reference is a
``use crate::...``, ``use super::...``, ``use self::...`` or ``use child::...``
declaration, or a ``crate::...`` / ``super::...`` path in code. Re-exports
(``pub use`` in ``lib.rs`` or a ``mod.rs``) are followed to the file that defines
the item, so ``crate::Name`` counts as an import of the file behind it. Code under
``#[cfg(test)]`` and test-only files do not count.

The check fails (exit status 1) on a cycle in either graph (each strongly
connected component of more than one file is printed with its edges), on an
import in grasp_core from a lower layer (``LAYERS``: the crate's folders) into
a higher one, and on a non-test source file over ``MAX_LINES`` lines (counted without its
``#[cfg(test)]`` items). ``ALLOWED_LONG`` names files allowed over the limit for
now; they are printed on every run.

Plain Python without dependencies, so that CI runs it before anything is built::

    python3 tools/check_layers.py [--graph]
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CRATES = {
    "grasp_core": ROOT / "crates/grasp_core/src",
    "grasp_py": ROOT / "crates/grasp_py/src",
}
MAX_LINES = 800
# grasp_core's layers, lowest first: a file may import from its own layer and
# the ones below. A file at the crate root is in the "root" layer when listed
# in ROOT_FILES; other root files and folders not listed here are reported as
# unfiled and not checked (code being added, to be filed in a layer).
LAYERS = ("root", "model", "collision", "planning", "problem", "report", "solver")
ROOT_FILES = frozenset({"lib", "error", "options", "penalty", "transform"})
# Files over MAX_LINES accepted for now (path relative to the repository root).
ALLOWED_LONG: frozenset[str] = frozenset()

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"


@dataclass
class Module:
    """One source file: its module path, cleaned text and what it declares."""

    path: Path
    segments: tuple[str, ...]
    text: str
    test_only: bool = False
    children: set[str] = field(default_factory=set)
    # name -> absolute path segments, for every `use` in the file.
    imports: dict[str, tuple[str, ...]] = field(default_factory=dict)
    globs: list[tuple[str, ...]] = field(default_factory=list)
    # absolute paths this file refers to (imports and paths in code).
    refs: list[tuple[str, ...]] = field(default_factory=list)


def blank_comments_and_strings(src: str) -> str:
    """Return ``src`` with comments, strings and char literals blanked.

    Newlines are kept, so offsets and line numbers stay those of ``src``.
    """
    out = list(src)
    i, n = 0, len(src)

    def blank(a: int, b: int) -> None:
        for k in range(a, min(b, n)):
            if out[k] != "\n":
                out[k] = " "

    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i)
            j = n if j < 0 else j
            blank(i, j)
            i = j
        elif src.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if src.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif src.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            blank(i, j)
            i = j
        elif (m := re.compile(r'b?r(#*)"').match(src, i)) and (
            i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")
        ):
            end = src.find('"' + m.group(1), m.end())
            j = n if end < 0 else end + 1 + len(m.group(1))
            blank(i, j)
            i = j
        elif c == '"':
            j = i + 1
            while j < n and src[j] != '"':
                j += 2 if src[j] == "\\" else 1
            blank(i, j + 1)
            i = j + 1
        elif c == "'":
            m = re.compile(r"'(\\.[^']*|[^\\'])'").match(src, i)
            if m:
                blank(i, m.end())
                i = m.end()
            else:  # a lifetime
                i += 1
        else:
            i += 1
    return "".join(out)


def item_end(text: str, start: int) -> int:
    """Return the offset just past the item starting at ``start``.

    The item ends at its first ``;`` outside brackets, or at the brace closing
    its first ``{``.
    """
    depth = 0
    for k in range(start, len(text)):
        c = text[k]
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
            if depth == 0 and c == "}":
                return k + 1
        elif c == ";" and depth == 0:
            return k + 1
    return len(text)


CFG_TEST = re.compile(r"#\[cfg\(test\)\]")


def test_ranges(text: str) -> list[tuple[int, int]]:
    """Return the ``(start, end)`` offsets of every ``#[cfg(test)]`` item."""
    ranges = []
    for m in CFG_TEST.finditer(text):
        k = m.end()
        # Skip further attributes of the same item.
        while True:
            rest = text[k:]
            stripped = rest.lstrip()
            k += len(rest) - len(stripped)
            if stripped.startswith("#["):
                k = item_end(text, k + 1)
            else:
                break
        ranges.append((m.start(), item_end(text, k)))
    return ranges


def without(text: str, ranges: list[tuple[int, int]]) -> str:
    """Return ``text`` with ``ranges`` blanked (newlines kept)."""
    out = list(text)
    for a, b in ranges:
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "
    return "".join(out)


def expand_use_tree(tree: str) -> list[tuple[list[str], str]]:
    """Expand a use tree into ``(path segments, local name)`` pairs.

    ``a::{b, c::d as e, f::*}`` gives ``(a,b) b``, ``(a,c,d) e``, ``(a,f,*) *``.
    """
    tree = re.sub(r"\s+", "", re.sub(r"\s+as\s+", "@", tree))
    results: list[tuple[list[str], str]] = []

    def split_top(s: str) -> list[str]:
        parts, depth, cur = [], 0, ""
        for ch in s:
            if ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
            if ch == "," and depth == 0:
                parts.append(cur)
                cur = ""
            else:
                cur += ch
        if cur:
            parts.append(cur)
        return parts

    def walk(prefix: list[str], s: str) -> None:
        brace = s.find("{")
        if brace >= 0 and s.endswith("}"):
            head = [p for p in s[:brace].split("::") if p]
            for part in split_top(s[brace + 1 : -1]):
                walk(prefix + head, part)
            return
        alias = None
        if "@" in s:
            s, alias = s.split("@", 1)
        segs = prefix + [p for p in s.split("::") if p]
        if segs and segs[-1] == "self":
            segs = segs[:-1]
        if segs:
            results.append((segs, alias or segs[-1]))

    walk([], tree)
    return results


def module_segments(src_dir: Path, path: Path) -> tuple[str, ...]:
    """Return the module path of ``path`` (``lib.rs``: empty; ``a/mod.rs``: ``a``)."""
    rel = path.relative_to(src_dir).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("lib", "mod"):
        parts = parts[:-1]
    return tuple(parts)


USE = re.compile(r"(?<![A-Za-z0-9_])use\s+([^;]+);")
PATH = re.compile(rf"(?<![A-Za-z0-9_:])((?:crate|super|self)(?:::{IDENT})+)")
MOD = re.compile(rf"(?<![A-Za-z0-9_])mod\s+({IDENT})\s*;")


def absolute(module: Module, segs: list[str]) -> tuple[str, ...] | None:
    """Return ``segs`` (as written in ``module``) from the crate root, or None if external."""
    base = list(module.segments)
    head = segs[0]
    if head == "crate":
        return tuple(segs[1:])
    if head in ("super", "self"):
        k = 0
        while k < len(segs) and segs[k] in ("super", "self"):
            if segs[k] == "super":
                base = base[:-1]
            k += 1
        return tuple(base + segs[k:])
    if head in module.children:
        return tuple(base + segs)
    return None


def load_crate(src_dir: Path) -> dict[tuple[str, ...], Module]:
    """Read every source file of one crate."""
    modules: dict[tuple[str, ...], Module] = {}
    for path in sorted(src_dir.rglob("*.rs")):
        text = blank_comments_and_strings(path.read_text(encoding="utf-8"))
        segs = module_segments(src_dir, path)
        modules[segs] = Module(path, segs, text)
    for m in modules.values():
        full = m.text
        for a, b in test_ranges(full):
            for decl in MOD.finditer(full, a, b):
                child = modules.get(m.segments + (decl.group(1),))
                if child is not None:
                    child.test_only = True
        m.text = without(full, test_ranges(full))
        m.children = {d.group(1) for d in MOD.finditer(full)}
        m.children |= set(re.findall(rf"(?<![A-Za-z0-9_])mod\s+({IDENT})\s*\{{", full))
    for m in modules.values():
        for use in USE.finditer(m.text):
            for segs, name in expand_use_tree(use.group(1)):
                target = absolute(m, segs)
                if target is None:
                    continue
                if name == "*":
                    m.globs.append(target[:-1])
                    m.refs.append(target[:-1])
                else:
                    m.imports[name] = target
                    m.refs.append(target)
        code = USE.sub(lambda u: " " * len(u.group(0)), m.text)
        for p in PATH.finditer(code):
            target = absolute(m, p.group(1).split("::"))
            if target is not None:
                m.refs.append(target)
    return modules


def resolve(
    modules: dict[tuple[str, ...], Module], path: tuple[str, ...], seen: frozenset = frozenset()
) -> tuple[str, ...] | None:
    """Return the module (file) that defines the item at ``path``, following re-exports."""
    if path in seen:
        return None
    seen = seen | {path}
    k = len(path)
    while k > 0 and path[:k] not in modules:
        k -= 1
    owner = path[:k]
    if owner not in modules:
        return None
    rest = path[k:]
    if not rest:
        return owner
    module = modules[owner]
    name = rest[0]
    if name in module.imports:
        found = resolve(modules, module.imports[name] + rest[1:], seen)
        return found if found is not None else owner
    for glob in module.globs:
        found = resolve(modules, glob + rest, seen)
        if found is not None and found != glob:
            return found
    return owner


def edges(modules: dict[tuple[str, ...], Module]) -> dict[tuple[str, ...], set[tuple[str, ...]]]:
    """Return file -> files it imports, over the non-test files."""
    graph: dict[tuple[str, ...], set[tuple[str, ...]]] = {}
    for key, m in modules.items():
        if m.test_only:
            continue
        out = graph.setdefault(key, set())
        for ref in m.refs:
            target = resolve(modules, ref)
            if target is not None and target != key and not modules[target].test_only:
                out.add(target)
    return graph


def cycles(graph: dict[tuple[str, ...], set[tuple[str, ...]]]) -> list[list[tuple[str, ...]]]:
    """Return the strongly connected components of more than one node (Tarjan)."""
    index: dict[tuple[str, ...], int] = {}
    low: dict[tuple[str, ...], int] = {}
    stack: list[tuple[str, ...]] = []
    on_stack: set[tuple[str, ...]] = set()
    found: list[list[tuple[str, ...]]] = []
    sys.setrecursionlimit(10000)

    def visit(v: tuple[str, ...]) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def layer_of(segments: tuple[str, ...]) -> str | None:
    """Return the layer of the grasp_core module ``segments``, or None when unfiled."""
    if not segments or (len(segments) == 1 and segments[0] in ROOT_FILES):
        return "root"
    return segments[0] if segments[0] in LAYERS else None


def upward_imports(
    modules: dict[tuple[str, ...], Module], graph: dict[tuple[str, ...], set[tuple[str, ...]]]
) -> tuple[list[str], list[str]]:
    """Return the imports from a lower layer into a higher one, and the unfiled files."""
    upward, unfiled = [], []
    for v in sorted(graph):
        if v == ():
            continue  # lib.rs re-exports every layer
        lv = layer_of(v)
        if lv is None:
            unfiled.append(name(modules[v]))
            continue
        for w in sorted(graph[v]):
            lw = layer_of(w)
            if lw is not None and LAYERS.index(lw) > LAYERS.index(lv):
                upward.append(f"{name(modules[v])} ({lv}) -> {name(modules[w])} ({lw})")
    return upward, unfiled


def code_lines(m: Module) -> int:
    """Return the number of lines of ``m`` outside its ``#[cfg(test)]`` items."""
    source = m.path.read_text(encoding="utf-8")
    cleaned = blank_comments_and_strings(source)
    test_lines = 0
    for a, b in test_ranges(cleaned):
        test_lines += cleaned.count("\n", a, b) + 1
    return source.count("\n") + (not source.endswith("\n")) - test_lines


def name(m: Module) -> str:
    """Return ``m``'s path relative to the repository root."""
    return str(m.path.relative_to(ROOT))


def main() -> int:
    """Run the checks on both crates and print what fails."""
    show_graph = "--graph" in sys.argv[1:]
    failures = 0
    for crate, src_dir in CRATES.items():
        modules = load_crate(src_dir)
        graph = edges(modules)
        if show_graph:
            for v in sorted(graph):
                targets = ", ".join(name(modules[w]) for w in sorted(graph[v]))
                print(f"{name(modules[v])} -> {targets}")
        for component in cycles(graph):
            failures += 1
            members = set(component)
            print(f"{crate}: import cycle among {len(component)} files:")
            for v in component:
                inside = sorted(w for w in graph[v] if w in members)
                targets = ", ".join(name(modules[w]) for w in inside)
                print(f"  {name(modules[v])} -> {targets}")
        if crate == "grasp_core":
            upward, unfiled = upward_imports(modules, graph)
            for line in upward:
                failures += 1
                print(f"{crate}: upward import {line}")
            for f in unfiled:
                print(f"{crate}: {f} is in no layer yet (not checked)")
        for m in modules.values():
            if m.test_only or m.path.name.startswith("test_"):
                continue
            lines = code_lines(m)
            if lines > MAX_LINES:
                if name(m) in ALLOWED_LONG:
                    print(f"{name(m)}: {lines} lines (allowed for now, limit {MAX_LINES})")
                else:
                    failures += 1
                    print(f"{name(m)}: {lines} lines without tests, over {MAX_LINES}")
    if failures:
        print(f"check_layers: {failures} problem(s)")
        return 1
    print("check_layers: no import cycle, no upward import, no source file over the limit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
