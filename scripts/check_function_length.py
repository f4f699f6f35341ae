#!/usr/bin/env python3
"""Lists the C++ functions under the given folders longer than a limit (issue 19: functions that
read in one screen). A longer function passes when a comment within the three lines above it says
why, with the marker 'long-function:'. Exit 1 when any function fails. Usage:
    check_function_length.py [--limit N] DIR...
The parser is a brace counter that skips comments, strings and character literals; a block is a
function body when the text before its '{' ends with ')' (plus qualifiers) and is not a control
statement or a lambda inside another function (lambdas count towards their function)."""
import os
import re
import sys

CONTROL = re.compile(r'\b(if|for|while|switch|catch|do|else)\s*(\(.*\))?\s*$')
QUALIFIERS = re.compile(r'\)\s*(const|noexcept|override|final|mutable|->\s*[\w:<>,\s\*&]+|\s)*$')


def strip(line, state):
    """The line without comments and literals; state carries an open /* comment across lines."""
    out, i = [], 0
    while i < len(line):
        if state['block']:
            j = line.find('*/', i)
            if j < 0:
                return ''.join(out)
            state['block'], i = False, j + 2
            continue
        c = line[i]
        if line.startswith('//', i):
            break
        if line.startswith('/*', i):
            state['block'], i = True, i + 2
            continue
        if c in '"\'':
            j = i + 1
            while j < len(line) and line[j] != c:
                j += 2 if line[j] == '\\' else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return ''.join(out)


def functions(path):
    raw = open(path, encoding='utf-8', errors='replace').read().split('\n')
    state, stack, found, head = {'block': False}, [], [], ''
    for n, line in enumerate(raw):
        code = strip(line, state)
        for k, ch in enumerate(code):
            if ch == '{':
                before = (head + ' ' + code[:k]).strip()
                in_function = any(kind == 'function' for kind, _ in stack)
                is_body = bool(QUALIFIERS.search(before)) and not CONTROL.search(before) and not in_function
                stack.append(('function' if is_body else 'block', n))
                head = ''
            elif ch == '}':
                if stack:
                    kind, start = stack.pop()
                    if kind == 'function':
                        found.append((start, n))
                head = ''
            elif ch == ';':
                head = ''
        head = (head + ' ' + code)[-400:] if code.strip() else head
    return raw, found


def main(argv):
    limit = 100
    if argv[:1] == ['--limit']:
        limit, argv = int(argv[1]), argv[2:]
    failures = []
    for root in argv:
        for dirpath, _, files in os.walk(root):
            for f in sorted(files):
                if not f.endswith(('.cpp', '.hpp', '.h', '.cc')):
                    continue
                path = os.path.join(dirpath, f)
                raw, found = functions(path)
                for start, end in found:
                    length = end - start + 1
                    if length <= limit:
                        continue
                    above = '\n'.join(raw[max(0, start - 4):start + 1])
                    if 'long-function:' in above:
                        continue
                    failures.append('%s:%d: %d lines (limit %d): %s' % (path, start + 1, length, limit, raw[start].strip()[:80]))
    for line in failures:
        print(line)
    print('function length: %d function(s) over %d lines without a long-function: comment' % (len(failures), limit))
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
