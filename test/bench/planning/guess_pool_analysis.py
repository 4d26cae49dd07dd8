#!/usr/bin/env python3
"""Hit rates of multistart guess-selection rules on planning_guess_pool data.

  build/bin/planning_guess_pool --seed 1 > pool1.csv
  build/bin/planning_guess_pool --seed 2 > pool2.csv
  test/bench/planning/guess_pool_analysis.py pool1.csv pool2.csv

For each problem the reference is the issue's "best known": the best feasible
objective of the default guess and the 30 random smooth guesses. A rule hits
when the best of its M starts is within 1 % of that. Printed per file and
combined: (hits, problems, iterations summed over the chosen starts).
"""
import collections
import csv
import sys


def load(path):
    problems = collections.OrderedDict()
    for row in csv.DictReader(open(path)):
        problems.setdefault((path, int(row['n']), int(row['seed'])), []).append(row)
    complete = max(len(v) for v in problems.values())
    return {k: v for k, v in problems.items() if len(v) == complete}


def objective(row):
    return float(row['objective']) if row['feasible'] == '1' else float('inf')


def evaluate(problems, rule, m):
    hits = iterations = 0
    for rows in problems.values():
        best = min(objective(r) for r in rows if r['kind'] == 'random' or r['name'] == 'default')
        chosen = rule(rows, m)
        got = min(objective(r) for r in chosen)
        iterations += sum(int(r['iterations']) for r in chosen)
        hits += (got - best) / max(1e-9, abs(best)) <= 0.01
    return hits, len(problems), iterations


FIXED = ['default', 'right90', 'left90', 'dive', 'climb', 'right180', 'left45_climb', 'right45_dive']


def fixed(rows, m):
    by_name = {r['name']: r for r in rows}
    return [by_name[n] for n in FIXED[:m]]


def ranked(weight, head=('default', 'right90', 'left90')):
    """ranked_guesses (multistart.hpp): a fixed head, then the pool by rollout score."""
    def rule(rows, m):
        by_name = {r['name']: r for r in rows}
        chosen = [by_name[n] for n in head][:m]
        pool = [r for r in rows if (r['name'].startswith('h') or r['name'].startswith('s_'))
                and r['name'] not in ('h90', 'h-90')]
        pool.sort(key=lambda r: float(r['rollout_objective']) + weight * float(r['rollout_violation']))
        return chosen + pool[:m - len(chosen)]
    return rule


def report(label, problems):
    print(f'{label}: {len(problems)} problems')
    print(f'  fixed list, M = 8: {evaluate(problems, fixed, 8)}')
    for weight in (0, 1, 10, 100, 1000, 10000):
        print(f'  ranked, weight {weight:>5}: M = 8 {evaluate(problems, ranked(weight), 8)}'
              f'  M = 4 {evaluate(problems, ranked(weight), 4)}')


def main(paths):
    combined = {}
    for path in paths:
        problems = load(path)
        combined.update(problems)
        report(path, problems)
    if len(paths) > 1:
        report('combined', combined)


if __name__ == '__main__':
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
