#!/usr/bin/env python3
"""Worst-case stack of every public libmdq function from gcc's call graph.

usage: stack_usage.py DIR [--budget FILE] [--table]
  DIR holds the *.ci files of a `gcc -O2 -fstack-usage -fcallgraph-info=su` build of lib/.
  Worst case of f = its own frame + the largest worst case among its callees (static call
  graph; the library has no recursion and no calls through pointers: both are errors here).
  Calls into libc / libm (sqrt, atan2, memcpy, ...) are counted as LIBM_ALLOWANCE bytes:
  their frames are not in the graph (they vary by libc; glibc's and newlib's are small).
  --budget FILE: lines `name bytes` (`*` = every other public function); exits 1 when a
  function's worst case exceeds its budget.  --table: markdown table.
  --header mdq.h: each public declaration must carry `/* stack: N B */` (its documented
  worst case) with N >= the measured value; exits 1 otherwise. The declarations are looked
  for in mdq.h and in the headers it includes with #include "..." (lib/'s module headers).
  --annotate mdq.h: rewrite those annotations to the measured values (in each header).
"""
import glob
import os
import re
import sys

LIBM_ALLOWANCE = 256

node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def load(d):
    frame, kind, where, edges = {}, {}, {}, {}
    for path in sorted(glob.glob(os.path.join(d, "*.ci"))):
        with open(path) as f:
            for line in f:
                m = node_re.search(line)
                if m:
                    title, label = m.group(1), m.group(2)
                    parts = label.split("\\n")
                    b = None
                    if len(parts) >= 3:
                        b = re.match(r"(\d+) bytes \((\w[\w,]*)\)", parts[-1])
                    if b:
                        frame[title] = int(b.group(1))
                        kind[title] = b.group(2)
                        where[title] = parts[1]
                    edges.setdefault(title, [])
                    continue
                m = edge_re.search(line)
                if m:
                    edges.setdefault(m.group(1), []).append(m.group(2))
    return frame, kind, where, edges


def worst(frame, edges):
    memo, path = {}, {}

    def go(f, stack):
        if f in memo:
            return memo[f]
        if f not in frame:           # libc / libm
            return LIBM_ALLOWANCE
        if f in stack:
            sys.exit("stack_usage: recursion through %s" % " -> ".join(stack + [f]))
        best, via = 0, None
        for g in set(edges.get(f, [])):
            w = go(g, stack + [f])
            if w > best:
                best, via = w, g
        memo[f] = frame[f] + best
        path[f] = via
        return memo[f]

    for f in frame:
        go(f, [])
    return memo, path


def chain(f, path, frame):
    out = []
    while f is not None:
        out.append(f.split(":")[-1] if f in frame else f + "(libm)")
        f = path.get(f)
    return " > ".join(out)


ANN = re.compile(r" */\* stack: (\d+) B \*/")


def decl_spans(lines, names):
    """name -> index of the line ending its declaration in the header."""
    out = {}
    for i, line in enumerate(lines):
        m = re.match(r"^[A-Za-z_][\w \*]*?\b(mdq_\w+)\(", line)
        if not m or m.group(1) not in names or line.startswith("#"):
            continue
        j = i
        while ");" not in lines[j]:
            j += 1
        out[m.group(1)] = j
    return out


def header_files(path):
    """path and the headers it includes with #include "x.h" (same directory), in order."""
    files = [path]
    with open(path) as f:
        for line in f:
            m = re.match(r'^#include "([\w.]+)"', line)
            if m:
                inc = os.path.join(os.path.dirname(path), m.group(1))
                if os.path.exists(inc) and inc not in files:
                    files.append(inc)
    return files


def header(path, memo, public, annotate):
    files = header_files(path)
    found, bad = set(), 0
    for p in files:
        with open(p) as f:
            found |= set(decl_spans(f.read().split("\n"), set(public)))
    for name in public:
        if name not in found:
            print("stack_usage: %s not declared in %s" % (name, " ".join(files)))
            bad += 1
    for p in files:
        bad += header_file(p, memo, public, annotate)
    return bad


def header_file(path, memo, public, annotate):
    with open(path) as f:
        lines = f.read().split("\n")
    spans = decl_spans(lines, set(public))
    only = re.compile(r"^ *\/\* stack: (\d+) B \*\/$")
    bad = 0
    if not spans:
        return 0
    for name in sorted(spans, key=lambda n: -spans[n]):     # bottom up: indices stay valid
        j = spans[name]
        nxt = j + 1 < len(lines) and only.match(lines[j + 1])
        m = ANN.search(lines[j]) or nxt
        if annotate:
            if nxt:
                del lines[j + 1]
            base = ANN.sub("", lines[j]).rstrip()
            tag = "/* stack: %d B */" % memo[name]
            if len(base) + 1 + len(tag) <= 100:
                lines[j] = base + " " + tag
            else:
                lines.insert(j + 1, " " * 4 + tag)
        elif not m:
            print("stack_usage: %s has no /* stack: N B */ in %s" % (name, path))
            bad += 1
        elif int(m.group(1)) < memo[name]:
            print("stack_usage: %s uses %d B, %s says %s B: update it (--annotate)"
                  % (name, memo[name], path, m.group(1)))
            bad += 1
    if annotate:
        with open(path, "w") as f:
            f.write("\n".join(lines))
    return bad


def main():
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    d = args[0]
    budget_file = args[args.index("--budget") + 1] if "--budget" in args else None
    frame, kind, where, edges = load(d)
    if not frame:
        sys.exit("stack_usage: no *.ci call graphs in %s" % d)
    memo, path = worst(frame, edges)
    # mdq_i_*: shared between lib/'s files (lib/mdq_internal.h), not part of the API
    public = sorted(f for f in frame if ":" not in f and not f.startswith("mdq_i_"))
    budgets, default = {}, None
    if budget_file:
        with open(budget_file) as f:
            for line in f:
                line = line.split("#")[0].split()
                if len(line) == 2:
                    if line[0] == "*":
                        default = int(line[1])
                    else:
                        budgets[line[0]] = int(line[1])
        for name in budgets:
            if name not in frame:
                sys.exit("stack_usage: budget for unknown function %s" % name)
    fail = 0
    if "--table" in args:
        print("| function | own frame | worst case | budget | deepest path |")
        print("|---|---:|---:|---:|---|")
    for f in public:
        b = budgets.get(f, default)
        over = b is not None and memo[f] > b
        fail += over
        if "--table" in args:
            print("| `%s` | %d | %d | %s | %s |" % (f, frame[f], memo[f], b if b else "-",
                                                 chain(f, path, frame)))
        else:
            print("%-32s %6d %6d %6s %s%s" % (f, frame[f], memo[f], b if b else "-",
                                            "OVER BUDGET  " if over else "", chain(f, path, frame)))
    if fail:
        print("stack_usage: %d function(s) over budget" % fail)
    for opt in ("--header", "--annotate"):
        if opt in args:
            fail += header(args[args.index(opt) + 1], memo, public, opt == "--annotate")
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
