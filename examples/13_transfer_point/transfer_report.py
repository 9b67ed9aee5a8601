#!/usr/bin/env python3
"""The transfer point's steady-state figures and plots, from the generic outputs of `demfem run`.

    python3 examples/13_transfer_point/transfer_report.py SCENE.prm OUTPUT_DIR [T0]

Reads the scene (the two belts, the feed rate) and, in OUTPUT_DIR, diagnostics.csv (each belt's
load impulse and support reactions), flow_feeder.csv, flow_receiver.csv (mass flow probes),
gravel_falling_on_feeder.csv, gravel_feeder.csv, gravel_in_flight.csv, gravel_receiver.csv (region probes). Over the steady
window from T0 (default 2.0 s) to the end it prints, for each belt:
  - the mass flow against the feed rate (mass conservation through the transfer);
  - the vertical load the gravel puts on it, the slope of its load impulse, against the closed
    form of a steady stream: a belt carries the weight of the gravel on it *and* of the gravel
    in the air above it, because in a steady state the stream hands the belt, per second, the
    downward momentum gravity gave it while it fell, plus the downward momentum it started
    with (the chute's inlet speed for the feeder; none for the receiver, for a stream that
    leaves the feeder horizontally);
  - its support reactions against its own weight plus that load (the belt's equilibrium);
and the mean sag of each span (the sag_*.csv probes);
and draws flow.png and loads.png with gnuplot. Standard library only; it reuses the scene and
CSV readers of examples/10_conveyor_belt/conveyor_report.py.
"""
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..',
                                '10_conveyor_belt'))
from conveyor_report import G, read_csv, read_scene  # noqa: E402


def window(rows, t0):
    return [r for r in rows if r['time'] >= t0]


def mean_and_error(values, blocks=5):
    """Mean and the standard error of `blocks` block means (the rows are correlated in time)."""
    n = len(values) // blocks
    if n == 0:
        return float('nan'), float('nan')
    means = [sum(values[k * n:(k + 1) * n]) / n for k in range(blocks)]
    m = sum(means) / blocks
    var = sum((x - m) ** 2 for x in means) / (blocks - 1)
    return m, math.sqrt(var / blocks)


def slope(rows, column):
    """Least-squares slope of column against time [unit/s]."""
    t = [r['time'] for r in rows]
    y = [r[column] for r in rows]
    tm, ym = sum(t) / len(t), sum(y) / len(y)
    return (sum((a - tm) * (b - ym) for a, b in zip(t, y)) /
            sum((a - tm) ** 2 for a in t))


def main():
    if len(sys.argv) not in (3, 4):
        print(__doc__, file=sys.stderr)
        return 2
    scene, out = read_scene(sys.argv[1]), sys.argv[2]
    t0 = float(sys.argv[3]) if len(sys.argv) == 4 else 2.0
    rate = float(scene['Insertion 1/Rate'])
    diag = read_csv(os.path.join(out, 'diagnostics.csv'))
    end = diag[-1]['time']
    if end <= t0 + 0.2:
        print(f'transfer_report: the run ends at t = {end:.3g} s, too soon for a steady window '
              f'from {t0} s', file=sys.stderr)
        return 1
    steady = window(diag, t0)
    print(f'transfer point, steady window {t0:.2f} .. {end:.2f} s, feed {rate:g} kg/s')

    mass = {}
    for name in ('falling_on_feeder', 'feeder', 'in_flight', 'receiver'):
        rows = window(read_csv(os.path.join(out, f'gravel_{name}.csv')), t0)
        mass[name] = mean_and_error([r['mass_kg'] for r in rows])
    print(f'  gravel falling from the chute {mass["falling_on_feeder"][0]:.3f} +- '
          f'{mass["falling_on_feeder"][1]:.3f} kg, '
          f'on the feeder {mass["feeder"][0]:.3f} +- {mass["feeder"][1]:.3f} kg, '
          f'in the air {mass["in_flight"][0]:.3f} +- {mass["in_flight"][1]:.3f} kg, on the '
          f'receiver {mass["receiver"][0]:.3f} +- {mass["receiver"][1]:.3f} kg')

    # the chute's stream enters with the downward speed of the inlet, which the feeder takes too
    inlet_vz = -float(scene['Insertion 1/Velocity'].split(',')[2])
    carried = {'feeder': (mass['feeder'][0] + mass['falling_on_feeder'][0]) * G + rate * inlet_vz,
               'receiver': (mass['receiver'][0] + mass['in_flight'][0]) * G}
    for k, name in enumerate(('feeder', 'receiver')):
        s = f'Structure {k + 1}'
        flow = mean_and_error(
            [r['mass_flow_kg_per_s'] for r in window(read_csv(os.path.join(out, f'flow_{name}.csv')), t0)])
        print(f'  {name}: mass flow {flow[0]:.3f} +- {flow[1]:.3f} kg/s '
              f'({100 * (flow[0] / rate - 1):+.1f} % of the feed)')
        load = -slope(steady, f'{name}_load_impulse_z')
        expected = carried[name]
        what = (f'the weight of the gravel on it and falling onto it + the inlet\'s momentum '
                f'flux {rate * inlet_vz:.2f} N' if name == 'feeder'
                else 'the weight of the gravel on it and in the air above it')
        print(f'    load of the gravel {load:.2f} N against {what}, '
              f'{expected:.2f} N ({100 * (load / expected - 1):+.1f} %)')
        length = float(scene[f'{s}/Mesh/Length'])
        width = float(scene[f'{s}/Mesh/Width'])
        thickness = float(scene[f'{s}/Mesh/Thickness'])
        weight = float(scene[f'{s}/Material/Density']) * length * width * thickness * G
        ids = [c[len(name) + len('_reaction_'):-2] for c in diag[0] if
               c.startswith(f'{name}_reaction_') and c.endswith('_z')]
        support = sum(sum(r[f'{name}_reaction_{i}_z'] for i in ids) for r in steady) / len(steady)
        print(f'    supports (ids {", ".join(ids)}) carry {support:.2f} N against its weight '
              f'{weight:.2f} N + the load {load:.2f} N = {weight + load:.2f} N '
              f'({100 * (support / (weight + load) - 1):+.2f} %)')

    sags = sorted(f[len('sag_'):-len('.csv')] for f in os.listdir(out)
                  if f.startswith('sag_') and f.endswith('.csv'))
    for name in sags:
        rows = window(read_csv(os.path.join(out, f'sag_{name}.csv')), t0)
        m = mean_and_error([r['mean_sag'] for r in rows])
        print(f'  sag {name}: {1e3 * m[0]:.2f} +- {1e3 * m[1]:.2f} mm (mean across the width)')

    header = list(diag[0].keys())
    col = {c: i + 1 for i, c in enumerate(header)}
    with open(os.path.join(out, 'flow.gp'), 'w') as f:
        f.write("set terminal pngcairo size 1000,600\nset output 'flow.png'\n"
                "set datafile separator ','\nset grid\nset key top left\n"
                "set xlabel 'time [s]'\nset ylabel 'mass flow [kg/s]'\n"
                "plot 'flow_feeder.csv' using 1:3 smooth bezier lw 2 title 'feeder, x = 1.2 m', "
                "'flow_receiver.csv' using 1:3 smooth bezier lw 2 title 'receiver, x = 2.9 m', "
                f"{rate} with lines dt 2 title 'feed rate'\n")
    with open(os.path.join(out, 'loads.gp'), 'w') as f:
        f.write("set terminal pngcairo size 1000,600\nset output 'loads.png'\n"
                "set datafile separator ','\nset grid\nset key top left\n"
                "set xlabel 'time [s]'\nset ylabel 'vertical support force [N]'\nplot ")
        curves = []
        for name in ('feeder', 'receiver'):
            ids = [c for c in header if c.startswith(f'{name}_reaction_') and c.endswith('_z')]
            total = '(' + '+'.join(f'${col[c]}' for c in ids) + ')'
            colour = '#9400d3' if name == 'feeder' else '#009e73'
            curves.append(f"'diagnostics.csv' using 1:{total} with lines lc rgb '{colour}' "
                          f"dt 3 notitle, 'diagnostics.csv' using 1:{total} smooth bezier "
                          f"lw 3 lc rgb '{colour}' title '{name}: all supports (smoothed)'")
        f.write(', '.join(curves) + '\n')
    for gp in ('flow.gp', 'loads.gp'):
        try:
            subprocess.run(['gnuplot', gp], cwd=out, check=True)
        except (OSError, subprocess.CalledProcessError) as e:
            print(f'transfer_report: gnuplot failed on {gp}: {e}', file=sys.stderr)
            return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
