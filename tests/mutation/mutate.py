#!/usr/bin/python3
"""The mutants of tests/mutation/mutants.txt: list them, check that each
snippet occurs exactly once, or apply one.

  mutate.py list   MUTANTS                   names, one a line
  mutate.py check  MUTANTS ROOT              every snippet found exactly once
  mutate.py file   MUTANTS NAME              the file a mutant changes
  mutate.py apply  MUTANTS ROOT NAME         change the file in place

A mutant is a block of "key = value" lines under a "[name]" header:
file (relative to ROOT), from (the exact original text), to (its
replacement), why (what the fault is). In from and to, "\\n" is a newline
and "\\\\" a backslash. Exit 3 when a snippet is not found exactly once
(the mutant would be a no-op, or ambiguous), 2 for a bad list or usage.
"""
import re
import sys


def fail(code, message):
    print(f"mutate.py: {message}", file=sys.stderr)
    sys.exit(code)


def unescape(text):
    return re.sub(r"\\(n|\\)", lambda m: "\n" if m.group(1) == "n" else "\\", text)


def load(path):
    mutants = []
    current = None
    with open(path, encoding="utf-8") as f:
        for line_no, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            header = re.fullmatch(r"\[([a-z0-9_]+)\]", line.strip())
            if header:
                current = {"name": header.group(1), "line": line_no}
                if any(m["name"] == current["name"] for m in mutants):
                    fail(2, f"{path}:{line_no}: mutant {current['name']} is defined twice")
                mutants.append(current)
                continue
            field = re.fullmatch(r"(file|from|to|why)\s*=\s?(.*)", line)
            if current is None or not field:
                fail(2, f"{path}:{line_no}: expected [name] or file/from/to/why = ..., got: {line}")
            key, value = field.group(1), field.group(2)
            if key in current:
                fail(2, f"{path}:{line_no}: {key} given twice for mutant {current['name']}")
            current[key] = unescape(value) if key in ("from", "to") else value
    for m in mutants:
        missing = [k for k in ("file", "from", "to", "why") if k not in m]
        if missing:
            fail(2, f"{path}:{m['line']}: mutant {m['name']} has no {', '.join(missing)}")
        if m["from"] == m["to"]:
            fail(2, f"{path}:{m['line']}: mutant {m['name']} replaces its snippet by itself")
    return mutants


def find(mutants, name):
    for m in mutants:
        if m["name"] == name:
            return m
    fail(2, f"no mutant named {name}")


def occurrences(root, m):
    try:
        with open(f"{root}/{m['file']}", encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        fail(3, f"mutant {m['name']}: {e}")
    return text, text.count(m["from"])


def main(argv):
    if len(argv) < 3:
        fail(2, __doc__)
    command, path = argv[1], argv[2]
    mutants = load(path)
    if command == "list" and len(argv) == 3:
        for m in mutants:
            print(m["name"])
    elif command == "file" and len(argv) == 4:
        print(find(mutants, argv[3])["file"])
    elif command == "check" and len(argv) == 4:
        bad = 0
        for m in mutants:
            _, n = occurrences(argv[3], m)
            if n != 1:
                print(f"mutant {m['name']}: snippet found {n} times in {m['file']}, not once: {m['from']!r}")
                bad += 1
        if bad:
            fail(3, f"{bad} of {len(mutants)} snippets are not found exactly once")
        print(f"{len(mutants)} mutants, every snippet found exactly once")
    elif command == "apply" and len(argv) == 5:
        m = find(mutants, argv[4])
        text, n = occurrences(argv[3], m)
        if n != 1:
            fail(3, f"mutant {m['name']}: snippet not found exactly once ({n} times) in {m['file']}: {m['from']!r}")
        with open(f"{argv[3]}/{m['file']}", "w", encoding="utf-8") as f:
            f.write(text.replace(m["from"], m["to"], 1))
    else:
        fail(2, __doc__)


if __name__ == "__main__":
    main(sys.argv)
