"""Envisat's modelled spin-down in June 2013 against the measured one.

Runs the embedded `envisat` scenario (32 runs over what is uncertain: the
eddy-current tensor, the spin axis within 3 deg, the residual moment) under
IGRF-14 and under the centred dipole, and prints, for each, the rate at
which the spin period grows, in ms per day (the slope of a least-squares
line through the daily periods of each run over the 30 days), as the median
and the 2.5-97.5% range over the runs, beside the 36.7 ms/day measured by
laser ranging in 2013 (Kucharski et al. 2014).

    python examples/envisat_spin_down.py [OUT_DIR]

(with the package installed: pip install ./python). About a minute on two
cores, most of it IGRF-14.
"""

import math
import sys
from pathlib import Path

import pyarrow.ipc

import despin

OBSERVED_MS_PER_DAY = 36.7


def slope_ms_per_day(path: Path, omega0_deg_s: float) -> float:
    t = pyarrow.ipc.open_file(str(path)).read_all()
    days = t.column("t_days").to_pylist()
    ratio = t.column("omega_ratio").to_pylist()
    # omega_ratio is |omega| / omega_0; the first sample is the scenario's spin.
    omega0 = math.radians(omega0_deg_s) / ratio[0]
    periods = [2 * math.pi / (r * omega0) for r in ratio]
    n = len(days)
    md, mp = sum(days) / n, sum(periods) / n
    slope = sum((d - md) * (p - mp) for d, p in zip(days, periods)) / sum((d - md) ** 2 for d in days)
    return 1000.0 * slope


def spin_down(scenario: despin.Scenario, out: Path):
    c = despin.run(scenario, out_dir=out, progress=False, resume=(out / "manifest.toml").is_file())
    rates = sorted(
        slope_ms_per_day(out / "trajectories" / f"run-{i:06d}.arrow", 2.6718) for i in range(c.runs.num_rows)
    )
    q = lambda p: rates[min(len(rates) - 1, max(0, round(p * (len(rates) - 1))))]
    return q(0.5), q(0.025), q(0.975), rates


def main():
    root = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("despin-envisat")
    igrf = despin.Scenario.embedded("envisat")
    dipole = despin.Scenario.from_text(igrf.text.replace('field = "igrf"', 'field = "dipole"'), "envisat, dipole")
    print(f"Envisat, June 2013, {igrf.runs} runs: the spin period's growth, ms/day (median [2.5%, 97.5%])")
    for name, scenario in [("IGRF-14 degree 13", igrf), ("centred dipole", dipole)]:
        median, low, high, _ = spin_down(scenario, root / name.split()[0].lower())
        print(f"  {name:<18} {median:6.1f} [{low:6.1f}, {high:6.1f}]   observed {OBSERVED_MS_PER_DAY}")


if __name__ == "__main__":
    main()
