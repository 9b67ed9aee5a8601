#!/usr/bin/env python3
"""Angle of repose of one or more finished pile runs, by the measure of README.md.

Usage: python3 examples/06_pile/angles.py output/06_pile output/06_pile_epsd

For each run directory: the last particles_*.vtu snapshot, the highest particle top per 5 mm
radial bin around the heap's centroid, and the slope of a straight line fitted to that profile
between 4 and 9.5 cm from the centroid (the functions of examples/07_wet_pile/profile.py).
"""
import importlib.util
import os
import sys

# examples/07_wet_pile/profile.py, loaded by path (the name `profile` is also a standard module)
_spec = importlib.util.spec_from_file_location(
    "pile_profile",
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "07_wet_pile", "profile.py"))
pile_profile = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pile_profile)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for d in sys.argv[1:]:
        snap = pile_profile.last_snapshot(d)
        parts = pile_profile.arrays(snap)
        prof = pile_profile.profile(parts)
        angle, n = pile_profile.slope(prof, 0.04, 0.095)
        print(f"{d}: {snap}: {len(parts)} particles, height {max(prof.values()) * 100:.2f} cm, "
              f"slope over 4-9.5 cm from the centroid ({n} bins): {angle:.1f} deg")


if __name__ == "__main__":
    main()
