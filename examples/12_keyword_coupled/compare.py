#!/usr/bin/env python3
"""Compares the outputs of the imported deck and of the hand-written scene, row by row.

    python3 examples/12_keyword_coupled/compare.py IMPORTED_OUTPUT BOX_OUTPUT

Prints, for the plate's centre deflection (centre.csv), the spheres' momentum (spheres.csv) and
the plate's energies, load impulse and support reaction (diagnostics.csv; the box's reaction is
the sum over its four clamped ids 0-3, the import's is its one SPC id 1), the largest difference
over the run against the largest value, and exits 1 if one is above 1e-7. Standard library only.
"""
import csv
import os
import sys


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a_dir, b_dir = sys.argv[1:]
    worst = 0.0
    checks = [
        ('centre.csv', 'uz', lambda r: r['uz'], lambda r: r['uz']),
        ('spheres.csv', 'momentum_z', lambda r: r['momentum_z'], lambda r: r['momentum_z']),
        ('diagnostics.csv', 'kinetic_translational', lambda r: r['kinetic_translational'],
         lambda r: r['kinetic_translational']),
        ('diagnostics.csv', 'plate_kinetic', lambda r: r['plate_kinetic'],
         lambda r: r['plate_kinetic']),
        ('diagnostics.csv', 'plate_strain', lambda r: r['plate_strain'],
         lambda r: r['plate_strain']),
        ('diagnostics.csv', 'plate_load_impulse_z', lambda r: r['plate_load_impulse_z'],
         lambda r: r['plate_load_impulse_z']),
        ('diagnostics.csv', 'support reaction z', lambda r: r['plate_reaction_1_z'],
         lambda r: sum(r[f'plate_reaction_{i}_z'] for i in range(4))),
    ]
    for name, what, get_a, get_b in checks:
        a, b = rows(os.path.join(a_dir, name)), rows(os.path.join(b_dir, name))
        if len(a) != len(b):
            sys.exit(f'{name}: {len(a)} rows against {len(b)}')
        scale = max(abs(get_b(r)) for r in b)
        diff = max(abs(get_a(p) - get_b(q)) for p, q in zip(a, b))
        rel = diff / scale if scale > 0 else diff
        worst = max(worst, rel)
        print(f'{what:24s} largest |value| {scale:.6e}  largest difference {diff:.3e} '
              f'(relative {rel:.1e})  final {get_a(a[-1]):.6e} vs {get_b(b[-1]):.6e}')
    sys.exit(0 if worst <= 1e-7 else 1)


main()
