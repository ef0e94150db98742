#!/usr/bin/python3
"""The case-file keys the programs read, found in their sources, against docs/case_keys.md.

    scripts/case_keys.py            lists every key read: key, where it is read, how (get_*, has...)
    scripts/case_keys.py --check    exits 1 naming each key read by the code that docs/case_keys.md
                                    does not document (the ctest test_case_keys_documented)

A key is found where a source passes a string literal to the case file's readers (get_*, has,
count) or builds one from a prefix (`w + ".min"`, an entry of an array of tables): a literal
dotted key must appear in the reference as written, `[N]` as `[]`; a suffix must end some key
documented there. The reference documents array-of-tables entries as `fluid.wall[].min`.
Uses Debian's python3, no third-party module.
"""
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
DOC = os.path.join(ROOT, "docs", "case_keys.md")
# The code that reads case files: each program's readers (the generic CaseFile accessors in
# coupling_lib/src/case_file.cc take the key as a variable: only its literal keys count).
SOURCES = ["coupling_lib/src/case_file.cc", "coupling_lib/src/coupling", "coupling_lib/launcher",
           "coupling_lib/src/output.cc",
           "fluid_mps/src", "structure_fem/src", "structure_rigid", "examples"]
CALL = re.compile(r"\.(get_[a-z_]+|has|count)\(\s*")
LITERAL = re.compile(r'"([A-Za-z_][\w]*(?:\[\d*\])?(?:\.[A-Za-z_][\w]*(?:\[\d*\])?)*)"')
SUFFIX = re.compile(r'\+\s*"(\.[A-Za-z_]\w*(?:\.[A-Za-z_]\w*)*)"')
TOKEN = re.compile(r"`([^`]+)`")
# Any literal naming a key of a section, also where it goes to a helper (read_faces(c,
# "structure.fixed")) or to require(); file names (structure.xdmf) are not keys.
SECTION_KEY = re.compile(r'"((?:fluid|structure|coupling|output|limits)(?:\[\d*\])?(?:\.[a-z_]+(?:\[\d*\])?)+)"')
NOT_KEY = (".xdmf", ".h5", ".csv", ".json", ".toml", ".log", ".png")
# A lambda that appends a suffix to a prefix (`auto vec = [&](const std::string& k) { ...
# key + "." + k ...}`), then called as vec("size").
LAMBDA = re.compile(r'auto (\w+) = \[&\]\(const std::string& (\w+)\)\s*\{[^}]*"\."\s*\+\s*\2\b')


def source_files():
    for s in SOURCES:
        p = os.path.join(ROOT, s)
        if os.path.isfile(p):
            yield p
            continue
        for d, _, files in os.walk(p):
            for f in sorted(files):
                if f.endswith((".cc", ".hpp", ".h", ".cpp")):
                    yield os.path.join(d, f)


def keys_in_code():
    """{key or .suffix: [file:line, ...]} for every key the readers are called with."""
    found = {}
    for path in source_files():
        rel = os.path.relpath(path, ROOT)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        for m in CALL.finditer(text):
            # The first argument: up to the first ',' or ')' at depth 0.
            depth, i = 0, m.end()
            while i < len(text):
                ch = text[i]
                if ch in "([{":
                    depth += 1
                elif ch in ")]}":
                    if depth == 0:
                        break
                    depth -= 1
                elif ch == "," and depth == 0:
                    break
                elif ch == '"':
                    i = text.index('"', i + 1)
                i += 1
            arg = text[m.end():i].strip()
            line = text.count("\n", 0, m.start()) + 1
            key = None
            s = SUFFIX.search(arg)
            lit = LITERAL.fullmatch(arg)
            if lit:
                key = re.sub(r"\[\d*\]", "[]", lit.group(1))
            elif s and not arg.startswith('"'):
                key = s.group(1)
            if key is None or key.startswith("-"):
                continue  # a variable key, or a command-line option (cl.opts.count("--out"))
            found.setdefault(key, []).append(f"{rel}:{line}")
        for m in SECTION_KEY.finditer(text):
            if not m.group(1).endswith(NOT_KEY):
                key = re.sub(r"\[\d*\]", "[]", m.group(1))
                line = text.count("\n", 0, m.start()) + 1
                where = found.setdefault(key, [])
                if not any(w.startswith(rel + ":") for w in where):
                    where.append(f"{rel}:{line}")
        for lam in LAMBDA.finditer(text):
            for m in re.finditer(r"\b" + lam.group(1) + r'\("([a-z_]+)"\)', text):
                line = text.count("\n", 0, m.start()) + 1
                found.setdefault("." + m.group(1), []).append(f"{rel}:{line}")
    return found


def documented():
    with open(DOC, encoding="utf-8") as f:
        text = f.read()
    return {t.strip() for t in TOKEN.findall(text)}


def main(argv):
    found = keys_in_code()
    if "--check" not in argv:
        for k in sorted(found):
            print(f"{k:45s} {', '.join(found[k])}")
        return 0
    try:
        doc = documented()
    except OSError as e:
        print(f"case_keys: error: {DOC}: {e.strerror}", file=sys.stderr)
        return 2
    missing = []
    for k, where in sorted(found.items()):
        if k.startswith("."):
            ok = any(d.endswith(k) for d in doc)
        else:
            ok = k in doc
        if not ok:
            missing.append(f"{k} (read at {where[0]})")
    if missing:
        print(f"case_keys: error: {len(missing)} key(s) read by the code are not in "
              f"docs/case_keys.md (add a row with the key in backticks): " + "; ".join(missing),
              file=sys.stderr)
        return 1
    print(f"case_keys: all {len(found)} keys read by the code are documented in docs/case_keys.md")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
