#!/usr/bin/env python3
"""The conveyor's steady-state figures and plots, from the generic outputs of `demfem run`.

    python3 examples/10_conveyor_belt/conveyor_report.py SCENE.prm OUTPUT_DIR

Reads the scene (belt geometry: a box with idler patches, or the belt generator's flat or
troughed belt with its idler stations; modulus, feed) and, in OUTPUT_DIR,
diagnostics.csv (support reactions), mass_flow.csv, gravel_span_K.csv, sag_span_K.csv and
centre_span_K.csv (the scene's probes). Prints the means over the last quarter of the feeding
time against statics and the tensioned clamped beam (with the troughed section's bending
stiffness for a troughed belt), and draws sag.png, idler_forces.png and
mass_flow.png with gnuplot. Standard library only.
"""
import csv
import math
import os
import re
import subprocess
import sys

G = 9.81


def read_scene(path):
    """{'Section/Sub/Entry': value} of a ParameterHandler text file (comments removed)."""
    entries, stack = {}, []
    with open(path) as f:
        for raw in f:
            line = raw.split('#', 1)[0].strip()
            if not line:
                continue
            if line.startswith('subsection '):
                stack.append(line[len('subsection '):].strip())
            elif line == 'end':
                stack.pop()
            elif line.startswith('set '):
                key, value = line[4:].split('=', 1)
                entries['/'.join(stack + [key.strip()])] = value.strip()
    return entries


def vector(text):
    return [float(x) for x in text.split(',')]


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return [{k: float(v) for k, v in r.items()} for r in rows]


def mean_after(rows, column, t0):
    values = [r[column] for r in rows if r['time'] >= t0]
    return sum(values) / len(values) if values else float('nan')


def cross_section(width, h, centre, trough):
    """Area and second moment about the horizontal centroidal axis of the belt's cross-section:
    the centre part and, troughed, two wings inclined by `trough`, each a thin rectangle along the
    mid-line of the generated section (fem_plugin::BeltGeometry: the mid-line runs h/2 below the
    top, the centre part c + h tan(trough/2) long, each wing (w - c)/2 + h/2 tan(trough/2))."""
    if trough == 0 or centre >= width:
        return width * h, width * h ** 3 / 12
    shift = 0.5 * h * math.tan(0.5 * trough)
    parts = [(centre + 2 * shift, 0.0, -0.5 * h)]  # (length, angle, centroid height)
    wing = 0.5 * (width - centre) + shift
    parts += 2 * [(wing, trough, -0.5 * h + 0.5 * wing * math.sin(trough))]
    area = sum(l * h for l, _, _ in parts)
    z_bar = sum(l * h * z for l, _, z in parts) / area
    inertia = sum(l * h / 12 * (l ** 2 * math.sin(a) ** 2 + h ** 2 * math.cos(a) ** 2)
                  + l * h * (z - z_bar) ** 2 for l, a, z in parts)
    return area, inertia


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    scene, out = read_scene(sys.argv[1]), sys.argv[2]
    belt = 'Structure 1/'
    young = float(scene[belt + 'Material/Young modulus'])
    density = float(scene[belt + 'Material/Density'])
    pretension = float(scene[belt + 'Material/Pretension'])
    name = scene.get(belt + 'Name', 'belt')
    if scene.get(belt + 'Mesh/Kind', 'box') == 'belt':
        # the belt generator (fem_plugin::BeltGeometry): idler station k has boundary id 6 + k
        mesh = belt + 'Mesh/'
        length, width = float(scene[mesh + 'Length']), float(scene[mesh + 'Width'])
        thickness = float(scene[mesh + 'Thickness'])
        trough = math.radians(float(scene.get(mesh + 'Trough angle', 0)))
        centre_width = float(scene.get(mesh + 'Centre width', 0)) or width / 3
        cells_along = int(scene[mesh + 'Cells along'])
        contact = float(scene[mesh + 'Idler contact length'])
        # station k: its centre roll 6 + 3k, its wing rolls 7 + 3k (y < 0) and 8 + 3k (y > 0)
        rolls = (0,) if centre_width >= width else (0, 1, 2)
        idlers = [(tuple(6 + 3 * k + r for r in rolls), float(x), contact)
                  for k, x in enumerate(scene[mesh + 'Idler positions'].split(','))]
    else:
        lower = vector(scene[belt + 'Mesh/Lower'])
        upper = vector(scene[belt + 'Mesh/Upper'])
        length, width, thickness = (upper[i] - lower[i] for i in range(3))
        trough, centre_width = 0.0, width
        cells_along = int(scene[belt + 'Mesh/Cells'].split(',')[0])
        # the idlers: the patches' centres in x, and the cell rows each holds flat
        patches = [p.split(':') for p in scene[belt + 'Patches'].split(';')]
        idlers = []
        for pid, box in patches:
            b = [float(x) for x in box.split()]
            idlers.append(((int(pid),), 0.5 * (b[0] + b[3]), b[3] - b[0]))
    idlers.sort(key=lambda i: i[1])
    supports = [0.0] + [x for _, x, _ in idlers] + [length]
    n_spans = len(supports) - 1
    dx = length / cells_along
    strip = []  # length of belt each idler holds flat: the face rows whose centre is inside
    for _, x, w in idlers:
        rows = math.floor((x + 0.5 * w) / dx - 0.5) - math.ceil((x - 0.5 * w) / dx - 0.5) + 1
        strip.append(rows * dx)
    feed = 'Insertion 1/'
    rate = float(scene[feed + 'Rate'])
    start = float(scene[feed + 'Start time'])
    inlet = vector(scene[feed + 'Inlet centre'])
    v_feed = vector(scene[feed + 'Velocity'])
    diag = read_csv(os.path.join(out, 'diagnostics.csv'))
    end = diag[-1]['time']  # the run's end (a run may be shortened with --end-time)
    if not end > start:
        sys.exit(f'conveyor_report: the run ended at {end} s, before the feed starts at {start} s')
    steady = end - 0.25 * (end - start)
    flow = read_csv(os.path.join(out, 'mass_flow.csv'))
    spans = [read_csv(os.path.join(out, f'gravel_span_{s + 1}.csv')) for s in range(n_spans)]
    sags = [read_csv(os.path.join(out, f'sag_span_{s + 1}.csv')) for s in range(n_spans)]
    centre = [read_csv(os.path.join(out, f'centre_span_{s + 1}.csv')) for s in range(n_spans)]

    def reaction(bid, axis='z'):
        return mean_after(diag, f'{name}_reaction_{bid}_{axis}', steady)

    tension = reaction(1, 'x')  # the head pulley pulls the belt along +x
    area, second_moment = cross_section(width, thickness, centre_width, trough)
    q_belt = density * area * G
    EI = young * second_moment
    k = math.sqrt(tension / EI)
    print(f'steady state: means over t >= {steady:.3f} s')
    m_flow = mean_after(flow, 'mass_flow_kg_per_s', steady)
    print(f'  mass flow at the section: {m_flow:.3f} kg/s against the feed {rate:.3f} kg/s '
          f'({100 * (m_flow / rate - 1):+.1f} %)')
    print(f'  belt tension {tension:.1f} N (pretension {pretension:.1f} N)')
    span_mass = [mean_after(spans[s], 'mass_kg', steady) for s in range(n_spans)]
    for s in range(n_spans):
        l = supports[s + 1] - supports[s]
        l_free = l - (0.5 * strip[s - 1] if s > 0 else 0) - (0.5 * strip[s] if s + 1 < n_spans else 0)
        q = q_belt + span_mass[s] / l * G
        string = q * l_free ** 2 / (8 * tension)
        beam = string * (1 - 4 / (k * l_free) * math.tanh(0.25 * k * l_free))
        mean_sag = mean_after(sags[s], 'mean_sag', steady)
        centre_sag = -mean_after(centre[s], 'uz', steady)
        print(f'  span {s + 1} (x = {supports[s]:.2f} .. {supports[s + 1]:.2f} m, free length '
              f'{l_free:.2f} m): sag {1e3 * centre_sag:.2f} mm on the centre line, '
              f'{1e3 * mean_sag:.2f} mm mean across the width; tensioned clamped beam '
              f'{1e3 * beam:.2f} mm (mean {100 * (mean_sag / beam - 1):+.1f} %), string '
              f'{1e3 * string:.2f} mm; {span_mass[s]:.2f} kg of gravel')
    total = reaction(0) + reaction(1)
    for j, (ids, x, _) in enumerate(idlers):
        force = sum(reaction(b) for b in ids)
        total += force
        left, right = supports[j + 1] - supports[j], supports[j + 2] - supports[j + 1]
        statics = 0.5 * (q_belt * (left + right) + span_mass[j] * G + span_mass[j + 1] * G)
        rolls = ''
        if len(ids) == 3:
            # each roll pushes along its own normal: a wing roll's force leans by the trough angle
            parts = []
            for b, where in zip(ids, ('centre', 'wing y<0', 'wing y>0')):
                fz, fy = reaction(b), reaction(b, 'y')
                parts.append(f'{where} {fz:.1f} N' + (
                    '' if where == 'centre' else
                    f' at {math.degrees(math.atan2(abs(fy), fz)):.2f} deg from vertical'))
            rolls = ' (z: ' + ', '.join(parts) + ')'
        print(f'  idler {j + 1} (x = {x:.2f} m): {force:.1f} N{rolls}; half the adjacent spans\' '
              f'weight {statics:.1f} N ({100 * (force / statics - 1):+.1f} %)')
    if trough > 0 and all(os.path.exists(os.path.join(out, f + '.csv'))
                          for f in ('kink_span_2', 'wing_edge_span_2')):
        # the trough angle at mid-span 2 from the kink's and the wing edge's displacements
        kink = read_csv(os.path.join(out, 'kink_span_2.csv'))
        edge = read_csv(os.path.join(out, 'wing_edge_span_2.csv'))
        wing = 0.5 * (width - centre_width)

        def angle(uy_k, uz_k, uy_e, uz_e):
            dy = wing * math.cos(trough) + uy_e - uy_k
            dz = wing * math.sin(trough) + uz_e - uz_k
            return math.degrees(math.atan2(dz, dy))
        steady_angle = angle(*(mean_after(kink, c, steady) for c in ('uy', 'uz')),
                             *(mean_after(edge, c, steady) for c in ('uy', 'uz')))
        first = [r for r in kink if r['time'] <= start][-1:], [r for r in edge if r['time'] <= start][-1:]
        unloaded = (angle(first[0][0]['uy'], first[0][0]['uz'], first[1][0]['uy'], first[1][0]['uz'])
                    if first[0] and first[1] else float('nan'))
        print(f'  trough angle of the +y wing at mid-span 2: {steady_angle:.2f} deg loaded, '
              f'{unloaded:.2f} deg unloaded (built {math.degrees(trough):.2f} deg)')
    belt_weight = q_belt * length
    size = 'Insertion 1/Size distribution/'
    r_mean = 0.5 * (float(scene.get(size + 'Min radius', 0)) + float(scene.get(size + 'Max radius', 0)))
    # the stream falls from the inlet until a sphere's underside meets the belt
    v_land = math.sqrt(v_feed[2] ** 2 + 2 * G * max(0.0, inlet[2] - r_mean))
    impact = rate * v_land
    carried = belt_weight + sum(span_mass) * G + impact
    print(f'  supports together {total:.1f} N; belt {belt_weight:.1f} N + gravel on the belt '
          f'{sum(span_mass) * G:.1f} N + the stream\'s momentum flux {impact:.1f} N = '
          f'{carried:.1f} N ({100 * (total / carried - 1):+.1f} %)')

    # plots
    with open(os.path.join(out, 'sag.gp'), 'w') as f:
        f.write("set terminal pngcairo size 1000,600\nset output 'sag.png'\n"
                "set datafile separator ','\nset key bottom right\nset grid\n"
                "set xlabel 'time [s]'\nset ylabel 'sag between supports [mm]'\nplot ")
        f.write(', '.join(
            f"'centre_span_{s + 1}.csv' using 1:(-$5*1e3) with lines lw 2 lc {s + 1} "
            f"title 'span {s + 1}, centre line', 'sag_span_{s + 1}.csv' using 1:($3*1e3) "
            f"with lines dt 2 lc {s + 1} title 'span {s + 1}, mean across the width'"
            for s in range(n_spans)) + '\n')
    header = list(diag[0].keys())
    col = {c: i + 1 for i, c in enumerate(header)}
    with open(os.path.join(out, 'idler_forces.gp'), 'w') as f:
        f.write("set terminal pngcairo size 1000,600\nset output 'idler_forces.png'\n"
                "set datafile separator ','\nset grid\nset key top left\nset xlabel 'time [s]'\n"
                "set ylabel 'support force on the belt, z [N]'\nplot ")
        curves = [((0,), 'tail pulley')] + [(ids, f'idler {j + 1}') for j, (ids, _, _) in
                                              enumerate(idlers)] + [((1,), 'head pulley')]
        f.write(', '.join(
            "'diagnostics.csv' using 1:(" +
            '+'.join(f"${col[f'{name}_reaction_{b}_z']}" for b in ids) +
            f") with lines title '{t}'" for ids, t in curves) + '\n')
    with open(os.path.join(out, 'mass_flow.gp'), 'w') as f:
        f.write("set terminal pngcairo size 1000,600\nset output 'mass_flow.png'\n"
                "set datafile separator ','\nset grid\nset key bottom right\n"
                "set xlabel 'time [s]'\nset ylabel 'kg/s'\n"
                f"plot 'mass_flow.csv' using 1:3 with lines lc rgb '#bbbbbb' title "
                f"'mass flux at the section (slab estimate)', 'mass_flow.csv' using 1:3 smooth "
                f"bezier lw 2 title 'smoothed', {rate} with lines dt 2 title 'feed rate'\n")
    for gp in ('sag.gp', 'idler_forces.gp', 'mass_flow.gp'):
        try:
            subprocess.run(['gnuplot', gp], cwd=out, check=True)
        except (OSError, subprocess.CalledProcessError) as e:
            print(f'conveyor_report: gnuplot failed on {gp}: {e}', file=sys.stderr)
            return 1
    print(f'written: {out} (sag.png, idler_forces.png, mass_flow.png)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
