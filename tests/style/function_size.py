#!/usr/bin/env python3
"""The function-size rule of STYLE.md and .clang-tidy (readability-function-size, LineThreshold 80),
checked without a compiler so that CI runs it on every commit: a function body spans at most
LIMIT lines (its closing brace's line less its opening brace's, as clang-tidy counts them), or a
NOLINTNEXTLINE(readability-function-size) comment in its head says why.

The sources are clang-formatted, so a scan suffices: comments, literals and preprocessor lines
blanked; a brace at namespace or class scope opens a function body when the text before it (since
the last ';', '{' or '}' there) has a parameter list, is no namespace, class or enum head, has no
'=' before its parameters, and ends as a function head does (a ')' with its qualifiers, a
trailing return type, or a member initializer). Lambdas and blocks inside a body are part of it.

Usage: function_size.py [--limit N] FILE...   Prints each violation; exit 1 if any."""
import re
import sys

LIMIT = 80
NOLINT = "NOLINTNEXTLINE(readability-function-size)"


def blank(s):
    return re.sub(r"[^\n]", " ", s)


def strip(text):
    """The text with comments, literals and preprocessor lines blanked, newlines kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        prev = text[i - 1] if i > 0 else "\n"
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif text.startswith('R"', i) and not (prev.isalnum() or prev == "_"):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = ")" + m.group(1) + '"'
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
        elif c == "'" and prev.isalnum() and i + 1 < n and text[i + 1].isalnum():
            j = i + 1  # a digit separator, 1'000
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(n, j + 1)
        elif c == "#" and not text[text.rfind("\n", 0, i) + 1:i].strip(" \t"):
            j = i
            while True:
                k = text.find("\n", j)
                k = n if k < 0 else k
                if k > 0 and text[k - 1] == "\\":
                    j = k + 1
                    continue
                break
            j = k
        else:
            out.append(c)
            i += 1
            continue
        out.append(blank(text[i:j]))
        i = j
    return "".join(out)


SCOPE = re.compile(r"\b(namespace|class|struct|union|enum|extern)\b")
ENDS_LIKE_FUNCTION = re.compile(
    r"(\)|\bconst|\bnoexcept|\boverride|\bfinal|\bmutable|&|\}|->\s*[\w:<>,\s*&]+)\s*$")
TEMPLATE = re.compile(r"\btemplate\s*<([^<>]|<([^<>]|<[^<>]*>)*>)*>")
ACCESS = re.compile(r"\b(public|private|protected)\s*:(?!:)")


def kind_of(head):
    """'scope' (namespace, class, enum, linkage), 'function', or 'init' (a brace initializer)."""
    h = TEMPLATE.sub(" ", " ".join(head.split()))
    before_params = h.split("(", 1)[0]
    if SCOPE.search(before_params):
        return "scope"
    if "(" not in h:
        return "init"
    for op in ("operator==", "operator!=", "operator<=", "operator>=", "operator="):
        before_params = before_params.replace(op, "")
    if "=" in before_params or not ENDS_LIKE_FUNCTION.search(h):
        return "init"
    return "function"


def violations(path, limit):
    raw = open(path, encoding="utf-8").read()
    lines = raw.split("\n")
    text = strip(raw)
    found = []
    stack = []  # (kind, line of '{', first line of the head)
    names = []  # beside each: the line of the function's name
    head_start, line = 0, 1
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
            continue
        if c not in "{};":
            continue
        in_function = any(k == "function" for k, _, _ in stack)
        in_init = bool(stack) and stack[-1][0] == "init"
        if c == ";":
            if not in_function and not in_init:
                head_start = i + 1
        elif c == "{":
            if in_function or in_init:
                stack.append(("block", line, 0))
                names.append(0)
                continue
            head = text[head_start:i]
            m = None
            for m in ACCESS.finditer(head):
                pass
            start = head_start + (m.end() if m else 0)
            start += len(text[start:i]) - len(text[start:i].lstrip())
            kind = kind_of(text[start:i])
            stack.append((kind, line, text.count("\n", 0, start) + 1))
            # Reported where clang-tidy reports it: after the template heads.
            named = start
            while (t := TEMPLATE.match(text, named)) and t.end() <= i:
                named = t.end() + len(text[t.end():i]) - len(text[t.end():i].lstrip())
            names.append(text.count("\n", 0, named) + 1)
            if kind != "init":
                head_start = i + 1
        else:
            if not stack:
                continue
            kind, opened, first = stack.pop()
            name_line = names.pop()
            if kind == "function" and line - opened > limit:
                head_lines = lines[max(0, first - 2):opened]
                if not any(NOLINT in l for l in head_lines):
                    found.append(
                        f"{path}:{name_line}: a function body of {line - opened} lines (limit "
                        f"{limit}): split it, or say why in a // {NOLINT}: comment in its head")
            if kind in ("function", "scope") and not any(k in ("function", "init") for k, _, _ in stack):
                head_start = i + 1
    return found


def main(argv):
    limit = LIMIT
    if len(argv) > 1 and argv[0] == "--limit":
        limit, argv = int(argv[1]), argv[2:]
    found = [v for path in argv for v in violations(path, limit)]
    for v in found:
        print(v)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
