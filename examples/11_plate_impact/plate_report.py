#!/usr/bin/env python3
"""The plate's momentum check and plot, from the generic outputs of `demfem run`.

    python3 examples/11_plate_impact/plate_report.py OUTPUT_DIR

The momentum the spheres lost (8 spheres of 5 mm steel at 5 m/s, against their momentum at the
end, `spheres.csv`) against the impulse the coupling handed to the plate, sum of L Dt_s
(`diagnostics.csv`, plate_load_impulse_z); draws plate_impact.png (centre deflection, support
reaction and its 0.25 ms mean) with gnuplot. Standard library only.
"""
import csv
import math
import os
import subprocess
import sys


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    spheres, diag = rows(os.path.join(out, 'spheres.csv')), rows(os.path.join(out, 'diagnostics.csv'))
    first, last = spheres[0], spheres[-1]
    lost = first['momentum_z'] - last['momentum_z']
    end = diag[-1]
    if abs(end['time'] - last['time']) > 1e-12:
        sys.exit(f'plate_report: the last rows of spheres.csv ({last["time"]} s) and '
                 f'diagnostics.csv ({end["time"]} s) are not at the same time')
    impulse = -end['plate_load_impulse_z']
    print(f'momentum the spheres lost {-lost:.6e} N s, impulse of the surface load '
          f'{impulse:.6e} N s (relative difference {abs(-lost - impulse) / impulse:.1e})')
    # support reaction: the sum over the four clamped edges, and its 0.25 ms block mean
    with open(os.path.join(out, 'reaction.csv'), 'w') as f:
        f.write('time,reaction_z,block_mean_z\n')
        block, acc, n, mean = 2.5e-4, 0.0, 0, 0.0
        t0 = diag[0]['time']
        for r in diag:
            z = sum(r[f'plate_reaction_{b}_z'] for b in range(4))
            acc, n = acc + z, n + 1
            if r['time'] - t0 >= block:
                mean, acc, n, t0 = acc / n, 0.0, 0, r['time']
            f.write(f'{r["time"]},{z},{mean}\n')
    with open(os.path.join(out, 'plate_impact.gp'), 'w') as f:
        f.write("set terminal pngcairo size 1000,700\nset output 'plate_impact.png'\n"
                "set datafile separator ','\nset multiplot layout 2,1\nset grid\n"
                "set ylabel 'centre deflection [mm]'\n"
                "plot 'centre.csv' using ($1*1e3):($5*1e3) with lines title 'plate centre'\n"
                "set xlabel 'time [ms]'\nset ylabel 'force [N]'\n"
                "plot 'reaction.csv' using ($1*1e3):2 with lines lc rgb '#bbbbbb' title "
                "'support reaction', '' using ($1*1e3):3 with lines lw 2 lc rgb '#1f77b4' "
                "title 'support reaction, 0.25 ms mean'\nunset multiplot\n")
    try:
        subprocess.run(['gnuplot', 'plate_impact.gp'], cwd=out, check=True)
    except (OSError, subprocess.CalledProcessError) as e:
        print(f'plate_report: gnuplot failed: {e}', file=sys.stderr)
        return 1
    print(f'written: {out} (plate_impact.png, reaction.csv)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
