"""No circular module dependencies inside a crate.

A module is a file under a crate's src/ (`a.rs` and `a/mod.rs` are `a`, `a/b.rs` is `a::b`;
an inline `mod x { .. }` belongs to its file). Module A depends on module B when A's code
names B's items: `use crate::b::..`, `crate::b::..`, `super::..`, `self::..`, or a path that
starts with a child module's name (`b::..` in b's parent). A path names the longest module
its segments reach; an item the crate root re-exports (`pub use b::Item;`, `pub use b::*;`)
counts as b's. Comments, strings, in-file test modules (`#[cfg(test)] mod tests`) and the
`$crate::` paths of macro bodies (they resolve in the expanding crate) are not read.

The rule is the layering of a tree of modules: among the children of one module (the crate
root's top-level modules, or the modules of one directory), each standing for its whole
subtree (`renderer` for renderer/*), the dependencies must not go round in a circle. A
module and its own descendants are one unit seen from outside, so a parent using its
children and a child using its parent's items (`super::`) are no circle; the crate root
(lib.rs, main.rs, bin/*.rs), which declares and re-exports modules, is no node.

A failure prints every circle, sibling by sibling, with the module of each step that names
the next. Run as a script to see the module counts per crate.
"""
import pathlib
import re
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]

IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
KEYWORDS_START = {"crate", "super", "self"}
ITEM = re.compile(
    r"\bpub(?:\s*\([^)]*\))?\s+(?:unsafe\s+|async\s+|const\s+|extern\s+\"C\"\s+)*"
    r"(?:struct|enum|fn|trait|type|const|static|union|mod)\s+([A-Za-z_][A-Za-z0-9_]*)"
)
MACRO_EXPORT = re.compile(r"macro_rules!\s*([A-Za-z_][A-Za-z0-9_]*)")


def crates():
    """Every crate of the repository: (name, src dir) for each tracked Cargo.toml beside a src/."""
    out = subprocess.run(
        ["git", "ls-files", "*Cargo.toml", "Cargo.toml"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout.split()
    found = []
    for toml in sorted(set(out)):
        src = (ROOT / toml).parent / "src"
        if src.is_dir():
            found.append((str((ROOT / toml).parent.relative_to(ROOT)) or ".", src))
    return found


def strip(text):
    """The code of a Rust file without comments, string and char literals (each replaced by a
    space, so that tokens stay apart) and without `$crate` paths."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
            out.append(" ")
            continue
        m = re.match(r'b?r(#*)"', text[i:])
        if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find('"' + m.group(1), i + m.end())
            i = n if end < 0 else end + 1 + len(m.group(1))
            out.append(' "" ')
            continue
        if c == '"':
            i += 1
            while i < n and text[i] != '"':
                i += 2 if text[i] == "\\" else 1
            i += 1
            out.append(' "" ')
            continue
        if c == "'":
            # a char literal ('x', '\n', '\u{..}') or a lifetime ('a)
            if i + 1 < n and text[i + 1] == "\\":
                j = text.find("'", i + 2)
                i = n if j < 0 else j + 1
                out.append(" ' ' ")
                continue
            if i + 2 < n and text[i + 2] == "'":
                i += 3
                out.append(" ' ' ")
                continue
        if c == "$" and text.startswith("crate", i + 1):
            i += 6
            out.append(" $crate ")
            continue
        out.append(c)
        i += 1
    return "".join(out)


def tokens(code):
    """Identifiers, `::` and the punctuation that shapes paths and blocks."""
    return re.findall(r"[A-Za-z_][A-Za-z0-9_]*|::|[{}();,*#\[\]!]|\$crate", code)


def module_files(src):
    """Module path (a tuple of names) -> file, for every .rs file of the crate; () is the root."""
    mods = {}
    for f in sorted(src.rglob("*.rs")):
        rel = f.relative_to(src)
        parts = list(rel.with_suffix("").parts)
        if parts[0] == "bin" or parts in (["lib"], ["main"], ["build"]):
            continue
        if parts[-1] == "mod":
            parts = parts[:-1]
        mods[tuple(parts)] = f
    return mods


def use_paths(toks, k):
    """The full paths of the use tree starting at toks[k] (after `use`); returns (paths, end)."""
    paths = []

    def tree(k, prefix):
        seg = list(prefix)
        while k < len(toks):
            t = toks[k]
            if t == "{":
                k += 1
                while toks[k] != "}":
                    k = tree(k, seg)
                    if toks[k] == ",":
                        k += 1
                return k + 1
            if t == "*":
                paths.append(seg + ["*"])
                return k + 1
            if t == "::":
                k += 1
                continue
            if IDENT.fullmatch(t) and t != "as":
                seg.append(t)
                k += 1
                continue
            if t == "as":
                k += 2  # the alias
                continue
            # , ; } end this path
            paths.append(seg)
            return k
        paths.append(seg)
        return k

    end = tree(k, [])
    while end < len(toks) and toks[end] != ";":
        end += 1
    return paths, end


def without_test_modules(toks):
    """Tokens without the `#[cfg(test)] mod name { .. }` blocks."""
    out, k = [], 0
    while k < len(toks):
        if toks[k : k + 6] == ["#", "[", "cfg", "(", "test", ")"] and k + 7 < len(toks):
            j = k + 7  # after ']'
            while j < len(toks) and toks[j] in ("pub", "(", "crate", ")"):
                j += 1
            if j + 2 < len(toks) and toks[j] == "mod" and toks[j + 2] == "{":
                depth, j = 1, j + 3
                while j < len(toks) and depth:
                    depth += {"{": 1, "}": -1}.get(toks[j], 0)
                    j += 1
                k = j
                continue
        out.append(toks[k])
        k += 1
    return out


def references(toks, here, mods):
    """(path of absolute segments) named by the file of module `here`."""
    children = {m[len(here)] for m in mods if len(m) == len(here) + 1 and m[: len(here)] == here}
    refs = []
    inline = []  # inline module names around the current token, with their brace depth
    depth = 0
    k = 0

    def absolute(seg):
        cur = list(here) + [name for name, _ in inline]
        if seg[0] == "crate":
            return seg[1:]
        if seg[0] == "self":
            return cur + seg[1:]
        if seg[0] == "super":
            i = 0
            while i < len(seg) and seg[i] == "super":
                cur = cur[:-1]
                i += 1
            return cur + seg[i:]
        if not inline and seg[0] in children:
            return list(here) + seg
        return None

    while k < len(toks):
        t = toks[k]
        if t == "mod" and k + 2 < len(toks) and IDENT.fullmatch(toks[k + 1]) and toks[k + 2] == "{":
            inline.append((toks[k + 1], depth))
            depth += 1
            k += 3
            continue
        if t == "{":
            depth += 1
        elif t == "}":
            depth -= 1
            if inline and inline[-1][1] == depth:
                inline.pop()
        elif t == "use":
            paths, end = use_paths(toks, k + 1)
            for p in paths:
                if p and (a := absolute(p)) is not None:
                    refs.append(a)
            k = end
            continue
        elif IDENT.fullmatch(t) and k + 1 < len(toks) and toks[k + 1] == "::" and (
            k == 0 or toks[k - 1] != "::"
        ):
            seg, j = [t], k + 1
            while j + 1 < len(toks) and toks[j] == "::" and IDENT.fullmatch(toks[j + 1]):
                seg.append(toks[j + 1])
                j += 2
            if t in KEYWORDS_START or t in children:
                if (a := absolute(seg)) is not None:
                    refs.append(a)
            k = j
            continue
        k += 1
    return refs


def graph(src):
    """The module graph of one crate: {module: set of modules it depends on}."""
    mods = module_files(src)
    code = {m: without_test_modules(tokens(strip(f.read_text(errors="replace")))) for m, f in mods.items()}
    # items of each module, for the root's glob re-exports
    items = {}
    for m, f in mods.items():
        text = strip(f.read_text(errors="replace"))
        items[m] = set(ITEM.findall(text)) | set(MACRO_EXPORT.findall(text))
    # the root's re-exports: item name -> module
    reexport = {}
    roots = [p for p in (src / "lib.rs", src / "main.rs") if p.exists()]
    for root in roots:
        toks = without_test_modules(tokens(strip(root.read_text(errors="replace"))))
        for k, t in enumerate(toks):
            if t == "use" and k > 0 and toks[k - 1] in ("pub", ")"):
                paths, _ = use_paths(toks, k + 1)
                for p in paths:
                    p = p[1:] if p and p[0] in ("crate", "self") else p
                    for cut in range(len(p), 0, -1):
                        if tuple(p[:cut]) in mods:
                            mod = tuple(p[:cut])
                            if p[cut:] == ["*"]:
                                for item in items[mod]:
                                    reexport.setdefault(item, mod)
                            elif len(p) > cut:
                                reexport[p[-1]] = mod
                            break

    def resolve(path):
        for cut in range(len(path), 0, -1):
            if tuple(path[:cut]) in mods:
                return tuple(path[:cut])
        if path and path[0] in reexport:
            return reexport[path[0]]
        return None  # the root or another crate

    # one graph of siblings per parent module: (parent) -> {child: {child: witness edge}}
    levels = {}
    for m in mods:
        for path in references(code[m], m, mods):
            t = resolve(path)
            if t is None or t == m or t[: len(m)] == m or m[: len(t)] == t:
                continue  # the root, another crate, the module itself, a parent or a child
            common = 0
            while m[common] == t[common]:
                common += 1
            parent = m[:common]
            a, b = m[: common + 1], t[: common + 1]
            levels.setdefault(parent, {}).setdefault(a, {}).setdefault(b, (m, t))
    return mods, levels


def cycles(edges):
    """The strongly connected components with more than one module, each as a circle
    (a path from one module back to it), by Tarjan's algorithm."""
    index, low, stack, on, comps = {}, {}, [], set(), []
    counter = [0]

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
                comps.append(sorted(comp))

    nodes = sorted(set(edges) | {w for e in edges.values() for w in e})
    edges = {v: set(edges.get(v, {})) for v in nodes}
    for v in nodes:
        if v not in index:
            visit(v)
    circles = []
    for comp in comps:
        members = set(comp)
        start = comp[0]
        # a shortest circle through start inside the component (breadth first)
        prev, frontier, found = {start: None}, [start], None
        while frontier and found is None:
            nxt = []
            for v in frontier:
                for w in sorted(edges[v] & members):
                    if w == start:
                        found = v
                        break
                    if w not in prev:
                        prev[w] = v
                        nxt.append(w)
                if found is not None:
                    break
            frontier = nxt
        path, v = [], found
        while v is not None:
            path.append(v)
            v = prev[v]
        circles.append((comp, list(reversed(path)) + [start]))
    return circles


def name(m):
    return "::".join(m) or "crate"


def unit(m, mods):
    """A sibling as printed: the module, with /* where it stands for a subtree."""
    nested = any(len(o) > len(m) and o[: len(m)] == m for o in mods)
    return name(m) + ("/*" if nested else "")


def report():
    """Per crate: its name, module count, dependency count between siblings, and circles
    (each a line: the siblings round the circle, then the module of each step)."""
    rows = []
    for crate, src in crates():
        mods, levels = graph(src)
        found = []
        for parent in sorted(levels):
            edges = levels[parent]
            for _, circle in cycles(edges):
                steps = [edges[a][b] for a, b in zip(circle, circle[1:])]
                text = (
                    " -> ".join(unit(m, mods) for m in circle)
                    + "  ("
                    + "; ".join(f"{name(x)} names {name(y)}" for x, y in steps)
                    + ")"
                )
                found.append((tuple(sorted(name(m) for m in circle[:-1])), text))
        n_deps = sum(len(e) for lv in levels.values() for e in lv.values())
        rows.append((crate, len(mods), n_deps, found))
    return rows


# Circles that stand in code this test's change did not own (issue 31 lists the crates' circles
# to remove); each is to leave this list with the change that breaks it. A circle not listed
# fails, and so does a listed one that is gone, so the list cannot outlive its circles.
KNOWN = set()


def test_no_crate_has_a_circle_of_modules():
    rows = report()
    for crate, n, e, found in rows:
        print(f"{crate}: {n} modules, {e} dependencies between siblings, {len(found)} circles")
    assert len(rows) >= 10, f"the crates were not found: {rows}"
    found = {(crate, key): text for crate, _, _, circles in rows for key, text in circles}
    new = [f"{crate}: {text}" for (crate, key), text in found.items() if (crate, key) not in KNOWN]
    assert not new, "circular module dependencies:\n" + "\n".join(new)
    gone = sorted(k for k in KNOWN if k not in found)
    assert not gone, f"these circles are gone: take them off KNOWN: {gone}"


def test_a_circle_is_found():
    """The checker itself: a dependency back from a module it depends on is a circle."""
    edges = {("a",): {("b",): 0}, ("b",): {("c",): 0}, ("c",): {("a",): 0}, ("d",): {("a",): 0}}
    found = cycles(edges)
    assert [circle for _, circle in found] == [[("a",), ("b",), ("c",), ("a",)]]


if __name__ == "__main__":
    for crate, n, e, found in report():
        print(f"{crate}: {n} modules, {e} dependencies between siblings, {len(found)} circles")
        for key, circle in found:
            known = " (known)" if (crate, key) in KNOWN else ""
            print(f"   circle{known}: {circle}")
