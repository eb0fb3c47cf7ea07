"""Writes ppigrf_values.in: IGRF-14 reference values from ppigrf 2.1.0 (an
independent implementation with the same coefficients), for the engine's
test of its own evaluation (engine/src/field/igrf.rs). Run: python ppigrf_values.py"""

import datetime
from pathlib import Path

import numpy as np
import ppigrf

DATES = ["1995-03-15", "2005-01-01", "2013-06-01", "2013-06-01T12:00:00", "2020-07-01", "2024-12-31", "2027-06-30"]
rows = []
points = [(c, l) for c in [5.0, 30.0, 61.86, 90.0, 118.0, 150.0, 175.0] for l in [-170.0, -60.0, 0.0, 45.0, 135.0]]
for i, (colat, lon) in enumerate(points):
    date = DATES[i % len(DATES)]
    r = 6371.2 + [300, 550, 765, 1000, 1500][i % 5]
    b = [float(np.ravel(x)[0]) for x in ppigrf.igrf_gc(r, colat, lon, datetime.datetime.fromisoformat(date))]
    rows.append(f'    ("{date}", {r!r}, {colat!r}, {lon!r}, [{b[0]!r}, {b[1]!r}, {b[2]!r}]),')
header = ("// ppigrf 2.1.0 igrf_gc (IGRF-14, degree 13): (date, r km, colatitude deg, east longitude deg,\n"
          "// [B_r, B_theta, B_phi] nT). Written by ppigrf_values.py.\n")
Path(__file__).with_name("ppigrf_values.in").write_text(header + "[\n" + "\n".join(rows) + "\n]\n")
