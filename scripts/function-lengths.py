#!/usr/bin/env python3
"""The longest function bodies of C++ sources (brace matching on comment- and string-stripped text; lambdas and
control blocks are not functions). Prints the longest first; with --max N, exits 1 if one is longer than N lines.
    scripts/function-lengths.py [--max N] [--top K] DIR...      (default: src apps, from the repository root)"""
import argparse, os, re, sys

CONTROL = re.compile(r'^\s*(if|for|while|switch|else|do|catch|try)\b')
SIGNATURE_END = re.compile(r'\)\s*(const)?\s*(override)?\s*(final)?\s*(noexcept)?\s*(->\s*[\w:<>, ]+)?\s*\{\s*$')
LAMBDA = re.compile(r'\[[^\]]*\]\s*(\([^)]*\))?\s*(mutable)?\s*(->\s*[\w:<>, ]+)?\s*\{\s*$|=\s*\[')

def strip(line):
    line = re.sub(r'"(\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(\\.|[^'\\])'", "''", line)
    return re.sub(r'//.*', '', line)

def functions(path):
    out, stack = [], []
    with open(path, encoding='utf-8', errors='replace') as f:
        lines = f.read().split('\n')
    for i, raw in enumerate(lines):
        for ch in strip(raw):
            if ch == '{':
                stack.append((i, raw))
            elif ch == '}' and stack:
                start, opener = stack.pop()
                if SIGNATURE_END.search(strip(opener)) and not CONTROL.search(opener) and not LAMBDA.search(strip(opener)):
                    out.append((i - start + 1, path, start + 1, opener.strip()[:80]))
    return out

def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('dirs', nargs='*', default=['src', 'apps'])
    ap.add_argument('--max', type=int, default=0)
    ap.add_argument('--top', type=int, default=10)
    a = ap.parse_args()
    found = []
    for d in a.dirs:
        for root, _, files in os.walk(d):
            for name in files:
                if name.endswith(('.cpp', '.h', '.hpp')):
                    found += functions(os.path.join(root, name))
    found.sort(reverse=True)
    for n, path, line, sig in found[:a.top]:
        print(f'{n:4d}  {path}:{line}  {sig}')
    if a.max and found and found[0][0] > a.max:
        print(f'function-lengths: {sum(1 for f in found if f[0] > a.max)} function(s) longer than {a.max} lines')
        return 1
    return 0

if __name__ == '__main__':
    sys.exit(main())
