#!/usr/bin/env python3
"""The share of a sample's solid contacts on the virgin branch, and how far the others are off it.

    usage: scripts/virgin-share.py SAMPLE... ('-' reads standard input)

For each sample file (wetgrain-sample 1: grains, then contact histories) prints the number of
solid contacts (history rows whose grains overlap), the share whose overlap is within 1 % of its
largest (the generator's header measure, docs/develop/decisions.md section 8), the share of the
normal spring force those carry (virgin spring K_N delta; unloading K_D = 2 K_N from the largest
overlap, both materials' ratio), and the 10/25/50/75/90th percentiles of delta_max / delta.
"""
import math
import sys


def read(path):
    text = sys.stdin.read() if path == '-' else open(path).read()
    grains, rows, mode = {}, [], None
    for line in text.splitlines():
        if not line or line.startswith('#'):
            continue
        t = line.split()
        if t[0] == 'grains':
            mode = 'grains'
        elif t[0] == 'contacts':
            mode = 'contacts'
        elif mode == 'grains' and len(t) == 8:
            grains[int(t[0])] = (float(t[1]), float(t[2]), float(t[3]))
        elif mode == 'contacts' and len(t) == 5:
            rows.append((int(t[0]), int(t[1]), float(t[3])))
    return grains, rows


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for path in sys.argv[1:]:
        grains, rows = read(path)
        ratios, force, virgin_force = [], 0.0, 0.0
        for i, j, largest in rows:
            (xi, yi, ri), (xj, yj, rj) = grains[i], grains[j]
            overlap = ri + rj - math.hypot(xi - xj, yi - yj)
            if overlap <= 0.0 or largest <= 0.0:
                continue
            on_virgin = overlap >= 0.99 * largest
            f = overlap if on_virgin else max(0.0, largest - 2.0 * (largest - overlap))
            force += f
            virgin_force += f if on_virgin else 0.0
            ratios.append(largest / overlap)
        ratios.sort()
        n = len(ratios)
        if n == 0:
            print(f'{path}: no solid contacts')
            continue
        share = sum(1 for r in ratios if r <= 1.0 / 0.99) / n
        q = ' '.join(f'{ratios[min(n - 1, int(p * n))]:.3f}' for p in (0.1, 0.25, 0.5, 0.75, 0.9))
        print(f'{path}: {n} solid contacts, {100 * share:.1f} % on the virgin branch carrying '
              f'{100 * virgin_force / force:.1f} % of the spring force; delta_max/delta percentiles '
              f'10/25/50/75/90: {q}')


if __name__ == '__main__':
    main()
