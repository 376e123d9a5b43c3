#!/usr/bin/env python3
"""Lists the longest C++ function bodies, longest first.

    scripts/longest_functions.py [--max-lines N] [--top K] [paths...]

Paths are files or folders (folders are searched for *.cc, *.cpp, *.h, *.hpp); default: libs/
of the repository. Prints `file:line  length  name` for every function, longest first (all of
them with --top 0, else the K longest and every function over the limit), and exits 1 when any
function is longer than --max-lines (default 120), 2 when a path does not exist, 0 otherwise.

A function is a brace block at namespace or class scope whose header (the text since the
previous `;`, `{` or `}` at that scope) ends in a parameter list: `name(...) [const] [noexcept]
[-> T] [: member(init), ...] {`. Its length is the number of lines from the line of its name to
the line of its closing brace. Comments, string and character literals (raw strings too) and
preprocessor lines are blanked before the scan, so braces inside them do not count; lambdas and
local classes count as part of the function that contains them. Class, struct, union, enum,
namespace and `extern "C"` blocks are scopes, not functions; an initializer such as
`int a[] = {1, 2};` or `Foo f{1};` is neither.

Python standard library only.
"""

import argparse
import bisect
import os
import re
import signal
import sys

SOURCE_EXTENSIONS = (".cc", ".cpp", ".cxx", ".h", ".hpp")
SCOPE_KEYWORDS = {"namespace", "class", "struct", "union", "enum"}
NOT_FUNCTION_NAMES = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof",
                      "static_assert", "noexcept", "alignas", "defined", "__attribute__", "requires"}


def blank_comments_and_literals(text):
    """Returns text of the same length and line layout with comments, literals and preprocessor
    directives replaced by spaces (newlines kept), so that positions and line numbers survive."""
    out = list(text)
    n = len(text)
    i = 0
    line_start = True  # only whitespace since the last newline

    def blank(a, b):
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "

    while i < n:
        c = text[i]
        if c == "\n":
            line_start = True
            i += 1
            continue
        if line_start and c == "#":
            # Preprocessor directive, with backslash continuations.
            j = i
            while j < n:
                if text[j] == "\n" and text[j - 1] != "\\":
                    break
                j += 1
            blank(i, j)
            i = j
            continue
        if c in " \t\r":
            i += 1
            continue
        line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            blank(i, j)
            i = j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            blank(i, j)
            i = j
            continue
        m = re.match(r'(?:u8|[uUL])?R"([^()\\ ]{0,16})\(', text[i:i + 24])
        if m and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            close = ")" + m.group(1) + '"'
            j = text.find(close, i + m.end())
            j = n if j < 0 else j + len(close)
            blank(i, j)
            i = j
            continue
        if c == '"' or (c == "'" and not (i > 0 and text[i - 1].isalnum())):
            # A quote after a digit or letter is a digit separator (1'000'000), not a literal.
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            blank(i, j)
            i = j
            continue
        i += 1
    return "".join(out)


def matching_brace_end(s, start):
    """Offset just after the '}' matching the '{' at s[start] (the end of s when unmatched)."""
    depth = 0
    for m in re.finditer(r"[{}]", s[start:]):
        depth += 1 if m.group(0) == "{" else -1
        if depth == 0:
            return start + m.end()
    return len(s)


def matching_paren_start(s, end):
    """Index of the '(' matching the ')' at s[end], or -1."""
    depth = 0
    for k in range(end, -1, -1):
        if s[k] == ")":
            depth += 1
        elif s[k] == "(":
            depth -= 1
            if depth == 0:
                return k
    return -1


def initializer_colon(header):
    """Index of the ':' that opens a constructor's member-initializer list in a header, or -1."""
    depth = 0
    k = 0
    while k < len(header):
        ch = header[k]
        if header.startswith("->", k) or header.startswith("::", k):
            k += 2
            continue
        if ch in "([{<":
            depth += 1
        elif ch in ")]}>":
            depth -= 1
        elif ch == ":" and depth == 0:
            before = header[:k].rstrip()
            if before.endswith(")") or re.search(r"\b(?:const|noexcept|override|final)\s*$", before):
                return k
        k += 1
    return -1


def strip_initializer_list(header):
    """Drops a constructor's member-initializer list (`: a_(x), b_{y}`) from the end of a header."""
    k = initializer_colon(header)
    return header if k < 0 else header[:k].rstrip()


def opens_member_initializer(header):
    """True when a '{' after this header is a braced member initializer (`: a_(x), b_{`), not a body."""
    h = " ".join(header.split())
    k = initializer_colon(h)
    if k < 0:
        return False
    return re.search(r"(?:^|,)\s*[A-Za-z_][\w:]*(?:\s*<[^()]*>)?\s*$", h[k + 1:]) is not None


NAME_RE = re.compile(r"((?:~\s*)?(?:operator\s*(?:\(\)|[^\s(]+|\s+[\w:<>*& ]+?)|[A-Za-z_]\w*(?:\s*<[^()]*?>)?"
                     r"(?:\s*::\s*(?:~\s*)?(?:operator\s*(?:\(\)|[^\s(]+)|[A-Za-z_]\w*(?:\s*<[^()]*?>)?))*))\s*$")


def function_name(header):
    """The function name of a block header, or None when the block is no function."""
    h = " ".join(header.split())
    if not h:
        return None
    first = re.match(r"[A-Za-z_]\w*", h)
    if first and first.group(0) in SCOPE_KEYWORDS:
        return None
    if re.match(r'extern\s+"?C', h) or h.startswith("extern \""):
        return None
    if re.match(r"(?:template\s*<.*>\s*)?(?:class|struct|union|enum)\b", h):
        return None
    h = strip_initializer_list(h)
    # Trailing qualifiers and a trailing return type.
    h = re.sub(r"\s*->\s*[^()]*(?:\([^()]*\)[^()]*)*$", "", h) if "->" in h else h
    while True:
        new = re.sub(r"\s*\b(?:const|noexcept|override|final|mutable|volatile|try)\s*$", "", h)
        new = re.sub(r"\s*&{1,2}\s*$", "", new)
        new = re.sub(r"\s*noexcept\s*\([^()]*\)\s*$", "", new)
        if new == h:
            break
        h = new
    if not h.endswith(")"):
        return None
    if re.search(r"=\s*(?:\[[^\]]*\]\s*)?\(", h) and "operator" not in h:
        return None  # `auto f = [&](int x) {` at namespace scope, `x = (...)`
    start = matching_paren_start(h, len(h) - 1)
    if start <= 0:
        return None
    m = NAME_RE.search(h[:start])
    if not m:
        return None
    name = re.sub(r"\s+", "", m.group(1)) if "operator" not in m.group(1) else " ".join(m.group(1).split())
    base = name.split("::")[-1]
    if base in NOT_FUNCTION_NAMES or base.startswith("__attribute__"):
        return None
    # A macro call such as TEST(Suite, Name) is a function too; keep its arguments in the name.
    if re.fullmatch(r"[A-Z][A-Z0-9_]{2,}", name):
        name = name + "(" + " ".join(h[start + 1:-1].split()) + ")"
    return name


def scan_functions(text):
    """Returns [(line, name, length_in_lines)] for each function body in C++ source text."""
    s = blank_comments_and_literals(text)
    newlines = [m.start() for m in re.finditer("\n", s)]

    def line_at(pos):
        return bisect.bisect_left(newlines, pos) + 1

    results = []
    # Open braces: (kind, name, name_offset); kind is "scope" (namespace, class), "function" or
    # "opaque" (anything else: an initializer, an enum). Inside a function or an opaque block no
    # header is examined, so lambdas, local classes and nested initializers belong to it.
    stack = []
    header_start = 0  # offset just after the last ; { } (or access specifier) at the current scope
    skip_to = 0  # end of a braced member initializer, which stays part of the header
    for m in re.finditer(r"[{};:]", s):
        i = m.start()
        if i < skip_to:
            continue
        ch = s[i]
        examine = all(kind == "scope" for kind, _, _ in stack)
        if ch == "{":
            kind, name, name_pos = "opaque", None, 0
            if examine:
                header = s[header_start:i]
                if opens_member_initializer(header):
                    skip_to = matching_brace_end(s, i)
                    continue
                name = function_name(header)
                if name is not None:
                    kind, name_pos = "function", header_start + name_offset(header, name)
                elif is_scope(header):
                    kind = "scope"
            stack.append((kind, name, name_pos))
            header_start = i + 1
        elif ch == "}":
            if stack:
                kind, name, name_pos = stack.pop()
                if kind == "function":
                    first = line_at(name_pos)
                    results.append((first, name, line_at(i) - first + 1))
            header_start = i + 1
        elif not examine:
            continue
        elif ch == ";":
            header_start = i + 1
        elif re.search(r"\b(?:public|private|protected)\s*$", s[header_start:i]) and s[i - 1:i + 1] != "::" \
                and s[i:i + 2] != "::":
            header_start = i + 1  # `public:` ends a header too
    return results


def name_offset(header, name):
    """Offset of the function's name in its header (the header's first character when not found)."""
    base = name.split("(")[0].split("::")[-1].split("<")[0].strip()
    m = re.search(r"(?<![\w~])~?" + re.escape(base.lstrip("~")) + r"\s*[(<]", header) if base else None
    if m:
        return m.start()
    return len(header) - len(header.lstrip())


def is_scope(header):
    h = " ".join(header.split())
    if re.match(r"(?:inline\s+)?namespace\b", h) or re.match(r'extern\s+"C', h) or h.startswith("extern "):
        return True
    if re.match(r"(?:template\s*<.*>\s*)?(?:class|struct|union)\b", h) and "=" not in h.split("{")[0]:
        return True
    return False


def source_files(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
        elif os.path.isdir(p):
            for root, dirs, files in os.walk(p):
                dirs.sort()
                for f in sorted(files):
                    if f.endswith(SOURCE_EXTENSIONS):
                        yield os.path.join(root, f)
        else:
            raise FileNotFoundError(p)


def main(argv=None):
    parser = argparse.ArgumentParser(description="List the longest C++ functions, longest first.")
    parser.add_argument("--max-lines", type=int, default=120,
                        help="exit 1 when a function is longer than this (default 120)")
    parser.add_argument("--top", type=int, default=20, help="print the K longest (0 = all; default 20)")
    parser.add_argument("paths", nargs="*", help="files or folders (default: libs/ of the repository)")
    args = parser.parse_args(argv)
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `| head` ends the listing quietly
    paths = args.paths or [os.path.relpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "libs"))]
    found = []
    try:
        for path in source_files(paths):
            with open(path, encoding="utf-8", errors="replace") as f:
                text = f.read()
            for line, name, length in scan_functions(text):
                found.append((length, os.path.normpath(path), line, name))
    except FileNotFoundError as e:
        print("longest_functions.py: no such file or folder: %s" % e, file=sys.stderr)
        return 2
    found.sort(key=lambda r: (-r[0], r[1], r[2]))
    over = [r for r in found if r[0] > args.max_lines]
    shown = found if args.top == 0 else found[:max(args.top, len(over))]  # every function over the limit
    for length, path, line, name in shown:
        print("%s:%d  %d  %s" % (path, line, length, name))
    if over:
        print("%d function(s) longer than %d lines" % (len(over), args.max_lines), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
