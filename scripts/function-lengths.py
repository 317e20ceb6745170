#!/usr/bin/env python3
"""Lines of every C++ function (and lambda-holding function) body in the files given, longest first.

    scripts/function-lengths.py apps/*.cpp apps/*.hpp [--max N]
    scripts/function-lengths.py apps --max 80 --max-total 1200

A folder stands for every file in it (C++ sources are read for functions, every file counts to
the total, as `wc -l folder/*` does).

A function is a brace block opened at namespace or class scope whose header (the text since the
previous ';', '{' or '}') has a parameter list and is not a class, struct, enum, namespace or an
initialiser. Its length counts the lines from the header's first line to the closing brace.
Strings, character literals and comments are skipped. With --max N, exits 1 if one is longer;
with --max-total N, exits 1 if the files hold more than N lines in all.
"""
import pathlib
import re
import sys


def strip(text):
    """The text with comments, strings and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (j + 1 - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = strip(open(path, encoding="utf-8").read())
    text = re.sub(r"^[ \t]*#.*$", "", text, flags=re.M)  # preprocessor lines
    found, stack, header_start = [], [], 0
    for i, c in enumerate(text):
        if c == "{":
            header = text[header_start:i]
            kind = "block"
            in_function = any(k == "function" for k, _, _ in stack)
            if not in_function:
                h = " ".join(header.split())
                if re.search(r"\b(namespace|extern \"C\")\b", h) or h == "":
                    kind = "scope"
                elif re.search(r"\b(class|struct|union|enum)\b", h) and "(" not in h.split(":")[0]:
                    kind = "scope"
                elif ")" in h and not h.rstrip().endswith("=") and not re.search(r"=\s*$", h):
                    kind = "function"
            first = header_start + len(header) - len(header.lstrip())
            stack.append((kind, first, h if kind == "function" and not in_function else ""))
            header_start = i + 1
        elif c == "}":
            kind, first, h = stack.pop() if stack else ("block", i, "")
            if kind == "function":
                line_a = text.count("\n", 0, first) + 1
                line_b = text.count("\n", 0, i) + 1
                name = re.search(r"([\w:~<>]+)\s*\(", h)
                found.append((line_b - line_a + 1, path, line_a, name.group(1) if name else h[:40]))
            header_start = i + 1
        elif c == ";":
            header_start = i + 1
    return found


def option(argv, name):
    if name not in argv:
        return None, argv
    k = argv.index(name)
    return int(argv[k + 1]), argv[:k] + argv[k + 2:]


def main(argv):
    limit, argv = option(argv, "--max")
    total_limit, argv = option(argv, "--max-total")
    files = []
    for a in argv:
        p = pathlib.Path(a)
        files += sorted(str(f) for f in p.iterdir() if f.is_file()) if p.is_dir() else [a]
    cpp = [f for f in files if f.endswith((".cpp", ".hpp", ".h", ".cc"))]
    rows = sorted((f for p in cpp for f in functions(p)), reverse=True)
    for n, path, line, name in rows:
        print(f"{n:5d}  {path}:{line}  {name}")
    total = sum(open(f, encoding="utf-8").read().count("\n") for f in files)
    print(f"{total:5d}  lines in {len(files)} files")
    status = 0
    if limit is not None and rows and rows[0][0] > limit:
        print(f"function-lengths: {rows[0][1]}:{rows[0][2]} {rows[0][3]} has {rows[0][0]} lines (more than {limit})")
        status = 1
    if total_limit is not None and total > total_limit:
        print(f"function-lengths: {total} lines in all (more than {total_limit})")
        status = 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
