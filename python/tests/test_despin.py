"""The Python package against the command line: the same library, the same
files, errors as exceptions with their fields, interruption and resume,
and tables that cross from Rust without a copy.

The despin binary these tests compare with is $DESPIN_BIN (tests/python.sh
sets it to the release build), else `despin` on PATH."""

import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.ipc
import pytest

import despin

HERE = Path(__file__).resolve().parent

# A small campaign: the typical satellite of the Rust tests' fixtures, two
# levels of F crossed with two moment directions, four initial directions
# each, 20 days (about a second on two cores).
TYPICAL = (HERE.parents[1] / "tests" / "fixtures" / "typical_satellite.toml").read_text()
SMALL = (
    'name = "small"\ndescription = "two F levels by two moment directions, 20 days"\nseed = 11\n'
    'horizon_years = 0.055\n[sampling]\ndesign = "factorial"\n'
    + TYPICAL.replace("scale_s_m4 = 62.5e3", "scale_s_m4 = { levels = [312500, 625000] }")
    .replace("magnitude_a_m2 = 10", "magnitude_a_m2 = 20")
    .replace('direction = "x"', 'direction = { levels = ["x", "z"] }')
    + "[initial]\nomega_deg_s = 2.0\ndirection = { fibonacci = 4 }\n"
    # The full model throughout, as these tests were written for (the
    # default averages a fast spin).
    + '[integrator]\naveraging = "off"\n'
)


def binary() -> str:
    path = os.environ.get("DESPIN_BIN") or shutil.which("despin")
    if not path:
        pytest.fail("no despin binary: set DESPIN_BIN (tests/python.sh does) or put despin on PATH")
    return path


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return path


def read_arrow(path: Path) -> pa.Table:
    with pa.OSFile(str(path)) as f:
        return pyarrow.ipc.open_file(f).read_all()


def test_the_embedded_scenarios_are_listed_as_the_command_line_lists_them():
    listed = despin.scenarios()
    names = [s["name"] for s in listed]
    out = subprocess.run([binary(), "scenarios"], check=True, capture_output=True, text=True).stdout
    assert names == [line.split()[0] for line in out.splitlines()]
    quick = next(s for s in listed if s["name"] == "quick")
    assert quick["runs"] == 96 and quick["description"]
    assert despin.Scenario.embedded("quick").runs == 96


def test_a_scenario_from_text_file_or_name_and_its_expansion(small):
    from_file = despin.Scenario.from_file(small)
    from_text = despin.Scenario.from_text(SMALL)
    assert (from_file.name, from_file.runs, from_file.seed) == ("small", 16, 11)
    assert from_text.text == from_file.text == SMALL
    assert from_file.source == str(small) and from_text.source == "<text>"
    design = from_file.expand()
    assert design.num_rows == 16
    assert design.column("run_id").to_pylist() == list(range(16))
    # The factor columns runs.arrow carries, in the scenario's units.
    assert sorted(set(design.column("body.magnetic_tensor.scale_s_m4").to_pylist())) == [312500, 625000]
    assert set(design.column("body.residual_moment.direction.z").to_pylist()) == {0.0, 1.0}
    assert "status" not in design.column_names
    assert design.schema.metadata[b"despin.scenario"].decode() == SMALL


def test_a_scenario_error_carries_its_path_line_and_key(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL.replace("inertia_kg_m2 = [2750, 2570, 4070]", "inertia_kg_m2 = [1, 1, 100]"))
    with pytest.raises(despin.ScenarioError) as caught:
        despin.Scenario.from_file(bad)
    e = caught.value
    assert isinstance(e, ValueError)
    line = SMALL.splitlines().index("inertia_kg_m2 = [2750, 2570, 4070]") + 1
    assert (e.path, e.line, e.key) == (str(bad), line, "body.inertia_kg_m2")
    # The message is the command line's.
    cli = subprocess.run([binary(), "run", str(bad), "-o", str(tmp_path / "x")], capture_output=True, text=True)
    assert cli.returncode == 2
    assert cli.stderr.strip() == f"despin: {e}"
    # Its message is the why alone; the path, line and key are its fields.
    assert str(e) == f"{bad}:{line}: body.inertia_kg_m2: {e.message}"
    assert str(bad) not in e.message and "triangle" in e.message
    with pytest.raises(despin.ScenarioError) as caught:
        despin.Scenario.from_text("name = 'x'\n[orbit]\naltitude_kn = 3\n")
    assert caught.value.key == "orbit.altitude_kn" and caught.value.line == 3
    with pytest.raises(despin.ScenarioError, match="did you mean `quick`"):
        despin.run("quik")
    with pytest.raises(despin.ScenarioError, match="no such file"):
        despin.Scenario.from_file(tmp_path / "missing.toml")
    # The constructor is not how one is made (it was an AttributeError of
    # a str, later): the message names the three ways.
    for wrong in ["quick", SMALL]:
        with pytest.raises(TypeError, match=r"use Scenario.embedded\(name\), Scenario.from_file\(path\)"):
            despin.Scenario(wrong)


def test_simulate_gives_the_trajectory_file_of_the_command_line(tmp_path, small):
    trajectory, per_orbit = despin.simulate(small, run=3, orbits=True)
    subprocess.run(
        [binary(), "simulate", str(small), "--run", "3", "-o", str(tmp_path / "t.arrow"),
         "--orbits", str(tmp_path / "o.arrow")],
        check=True, capture_output=True,
    )
    assert trajectory.equals(read_arrow(tmp_path / "t.arrow"), check_metadata=True)
    assert per_orbit.equals(read_arrow(tmp_path / "o.arrow"), check_metadata=True)
    assert trajectory.schema.metadata[b"despin.run_id"] == b"3"
    assert despin.simulate(small, run=3).equals(trajectory)


def test_simulate_torques_gives_the_command_line_s_torque_columns(tmp_path, small):
    trajectory, per_orbit = despin.simulate(small, run=1, orbits=True, torques=True)
    subprocess.run(
        [binary(), "simulate", str(small), "--run", "1", "--torques", "-o", str(tmp_path / "t.arrow"),
         "--orbits", str(tmp_path / "o.arrow")],
        check=True, capture_output=True,
    )
    assert trajectory.equals(read_arrow(tmp_path / "t.arrow"), check_metadata=True)
    assert per_orbit.equals(read_arrow(tmp_path / "o.arrow"), check_metadata=True)
    assert "torque_eddy_z" in trajectory.column_names and "q_w" in trajectory.column_names
    assert "torque_gravity_gradient_rms" in per_orbit.column_names
    # The plain columns are the plain run's.
    plain = despin.simulate(small, run=1)
    assert trajectory.select(plain.column_names).equals(plain)


def test_a_campaign_is_the_command_lines_byte_for_byte(tmp_path, small):
    c = despin.run(small, out_dir=tmp_path / "py", progress=False)
    subprocess.run([binary(), "run", str(small), "-o", str(tmp_path / "cli")], check=True, capture_output=True)
    for name in ["runs", "regimes", "regimes_over_time", "deceleration", "final_regime_times", "cross_table"]:
        ours = (tmp_path / "py" / f"{name}.arrow").read_bytes()
        assert ours == (tmp_path / "cli" / f"{name}.arrow").read_bytes(), name
    cli_runs = read_arrow(tmp_path / "cli" / "runs.arrow")
    assert c.runs.equals(cli_runs, check_metadata=True)
    assert c.out_dir == tmp_path / "py"
    assert c.regimes.column_names[:2] == ["group", "body.magnetic_tensor.scale_s_m4"]
    assert c.cross_table is not None and c.sensitivity is None
    # A failed run would be a row, not an exception: every row has a status.
    assert set(c.runs.column("status").to_pylist()) <= {"ok", "failed"}
    # The same tables read back and recomputed from runs.arrow alone.
    again = despin.open_campaign(tmp_path / "py")
    assert again.regimes.equals(c.regimes, check_metadata=True)
    (tmp_path / "py" / "regimes.arrow").unlink()
    assert despin.analyze(tmp_path / "py").regimes.equals(c.regimes, check_metadata=True)
    # A format asked for is remembered, and one dropped is removed, as on
    # the command line.
    despin.analyze(tmp_path / "py", format="both")
    assert (tmp_path / "py" / "regimes.parquet").is_file()
    assert 'format = "both"' in (tmp_path / "py" / "manifest.toml").read_text()
    despin.analyze(tmp_path / "py")
    assert (tmp_path / "py" / "regimes.parquet").is_file(), "kept without a format"
    # The files of the dropped format are removed, and Python is told so
    # (the library's warnings become Python warnings).
    with pytest.warns(UserWarning, match=r"removed .*regimes\.parquet.* now arrow"):
        despin.analyze(tmp_path / "py", format="arrow")
    assert not list((tmp_path / "py").glob("*.parquet"))


def test_results_go_on_to_pandas_and_polars(tmp_path, small):
    polars = pytest.importorskip("polars")
    pytest.importorskip("pandas")
    c = despin.run(small, out_dir=tmp_path / "c", progress=False, format="both")
    df = c.regimes.to_pandas()
    assert list(df.columns) == c.regimes.column_names and len(df) == c.regimes.num_rows
    pl = polars.from_arrow(c.runs)
    assert pl.shape == (16, c.runs.num_columns)
    assert pl["run_id"].to_list() == list(range(16))
    assert (tmp_path / "c" / "regimes.parquet").is_file()


def test_a_thread_count_below_one_is_refused_by_name(tmp_path, small):
    # 0 meant all cores (the command line refuses it), and a negative count
    # raised an OverflowError from the conversion.
    for threads in (0, -2, 1.5):
        with pytest.raises(ValueError, match=r"threads=.*: must be a whole number of at least 1 \(None for all cores\)"):
            despin.run(small, out_dir=tmp_path / "t", threads=threads, progress=False)
    assert not (tmp_path / "t").exists()
    with pytest.raises(ValueError, match="threads=0: must be a whole number of at least 1"):
        despin.extend(tmp_path, runs=5, threads=0)
    # The other counts likewise, by name (they raised OverflowError).
    with pytest.raises(ValueError, match="run=-1: must be a whole number of at least 0"):
        despin.simulate(small, run=-1)
    with pytest.raises(ValueError, match=r"run=99: .* has runs 0\.\."):
        despin.simulate(small, run=99)
    with pytest.raises(ValueError, match="degree=-1: must be a whole number of at least 1"):
        despin.field("2020-01-01", 0.0, 0.0, 500.0, degree=-1)
    with pytest.raises(ValueError, match="runs=-5: must be a whole number of at least 1"):
        despin.extend(tmp_path, runs=-5)
    # A numpy integer is a whole number.
    import numpy
    assert despin.simulate(small, run=numpy.int64(1)).num_rows > 0


def test_a_refused_resume_raises_with_its_reason(tmp_path, small):
    despin.run(small, out_dir=tmp_path / "c", progress=False)
    with pytest.raises(despin.CampaignError, match="already holds a campaign: pass resume=True to continue it, or choose another out_dir"):
        despin.run(small, out_dir=tmp_path / "c", progress=False)
    other = despin.Scenario.from_text(SMALL.replace("seed = 11", "seed = 12"))
    with pytest.raises(despin.CampaignError, match="was started with a different scenario"):
        despin.run(other, out_dir=tmp_path / "c", resume=True, progress=False)
    with pytest.raises(despin.CampaignError, match="no runs.arrow here"):
        despin.open_campaign(tmp_path)
    with pytest.raises(ValueError, match="a shard is K/N"):
        despin.run(small, out_dir=tmp_path / "d", shard="2", progress=False)


POPULATION_TABLE = """# two objects
id,name,class,altitude_km,mass_kg,length_m,diameter_m,inertia_x_kg_m2,inertia_y_kg_m2,inertia_z_kg_m2
s1,Stage one,stage,780,1400,6.5,2.4,,,
t1,Typical,satellite,770,,,,2750,2570,4070
"""
POPULATION = (
    'name = "pop"\nseed = 4\nhorizon_years = 0.3\nsample_interval_days = 2\n'
    '[sampling]\ndesign = "monte-carlo"\n[population]\nobjects = "objects.csv"\ndraws_per_object = 3\n'
    "[orbit]\naltitude_km = 800\ninclination_deg = 98\n"
    "[body]\ninertia_kg_m2 = [{ relative_normal = 0.1 }, { relative_normal = 0.1 }, { relative_normal = 0.1 }]\n"
    '[body.magnetic_tensor]\nkind = "spherical"\nscale_s_m4 = 2e6\n'
    '[initial]\nomega_deg_s = 1\ndirection = "isotropic"\n[analysis]\nwindow_years = 0.1\n'
    '[integrator]\naveraging = "off"\n'
)


def test_a_population_runs_from_its_table_and_grows_like_the_command_line(tmp_path):
    (tmp_path / "objects.csv").write_text(POPULATION_TABLE)
    (tmp_path / "pop.toml").write_text(POPULATION)
    (tmp_path / "pop5.toml").write_text(POPULATION.replace("draws_per_object = 3", "draws_per_object = 5"))
    s = despin.Scenario.from_file(tmp_path / "pop.toml")
    assert s.runs == 6 and "written in by despin" in s.text
    c = despin.run(s, out_dir=tmp_path / "py", progress=False)
    assert c.regimes.column_names[:3] == ["group", "name", "class"]
    assert set(c.population.column("t_years").to_pylist()) == {0.3}
    assert c.rank_correlations is None
    # Grown to 5 draws per object: the command line's campaign of 5 from the start.
    grown = despin.extend(tmp_path / "py", draws_per_object=5, progress=False)
    assert grown.runs.num_rows == 10
    subprocess.run([binary(), "run", str(tmp_path / "pop5.toml"), "-o", str(tmp_path / "cli")], check=True, capture_output=True)
    for name in ["runs", "regimes", "population"]:
        assert (tmp_path / "py" / f"{name}.arrow").read_bytes() == (tmp_path / "cli" / f"{name}.arrow").read_bytes(), name
    with pytest.raises(despin.CampaignError, match="is a population: give draws_per_object=N"):
        despin.extend(tmp_path / "py", runs=20, progress=False)
    (tmp_path / "objects.csv").write_text(POPULATION_TABLE.replace("780,", "-1,"))
    with pytest.raises(despin.ScenarioError) as e:
        despin.Scenario.from_file(tmp_path / "pop.toml")
    assert (e.value.key, e.value.line) == ("altitude_km", 3)
    assert e.value.path.endswith("objects.csv") and "row 1 (s1): must be above the surface" in e.value.message


def test_sensitivity_returns_the_indices_and_the_campaign(tmp_path):
    text = SMALL.replace('design = "factorial"', 'design = "saltelli"\nruns = 8')
    text = text.replace("{ levels = [312500, 625000] }", "{ uniform = [312500, 625000] }")
    text = text.replace('direction = { levels = ["x", "z"] }', 'direction = "isotropic"')
    text = text.replace("direction = { fibonacci = 4 }", 'direction = "isotropic"')
    # 20 days: every run still braking, which the library says, as warnings.
    with pytest.warns(UserWarning) as said:
        indices, c = despin.sensitivity(despin.Scenario.from_text(text), out_dir=tmp_path / "s", progress=False)
    said = [str(w.message) for w in said]
    assert any("40 runs still braking at the horizon" in m for m in said), said
    assert any(m.startswith("deceleration_days: the same") and "no variance" in m for m in said), said
    assert c.sensitivity.equals(indices)
    factors = set(indices.column("factor").to_pylist())
    assert factors == {"body.magnetic_tensor.scale_s_m4", "body.residual_moment.direction", "initial.direction"}
    # 20 days: every run still braking, so deceleration_days has no variance.
    assert set(indices.column("output").to_pylist()) >= {"final_omega_mean", "deceleration_efold_days"}
    assert c.runs.num_rows == 8 * (3 + 2)
    with pytest.raises(despin.CampaignError, match="must be \"saltelli\""):
        despin.sensitivity("quick", out_dir=tmp_path / "q", progress=False)


def test_a_large_column_crosses_without_a_copy():
    table, address = despin._despin.zero_copy_probe(1_000_000)
    column = table.column("x").chunks[0]
    assert column.buffers()[1].address == address
    assert column[999_999].as_py() == 999_999.0


INTERRUPT = """
import despin, sys
despin.run(sys.argv[1], out_dir=sys.argv[2], threads=2, progress=False)
"""


def test_keyboard_interrupt_stops_within_seconds_and_resume_continues(tmp_path):
    # Long enough that it is running when interrupted: 64 runs of 2 years.
    text = SMALL.replace("horizon_years = 0.055", "horizon_years = 2").replace("fibonacci = 4", "fibonacci = 16")
    scenario = tmp_path / "long.toml"
    scenario.write_text(text)
    out = tmp_path / "c"
    child = subprocess.Popen([sys.executable, "-c", INTERRUPT, str(scenario), str(out)],
                             stderr=subprocess.PIPE, text=True)
    # Wait until some runs are durable, then interrupt as Ctrl-C would.
    deadline = time.time() + 120
    while time.time() < deadline and not ((out / "journal.bin").is_file() and (out / "journal.bin").stat().st_size > 2000):
        time.sleep(0.1)
    sent = time.time()
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=30)
    stopped = time.time() - sent
    assert child.returncode != 0 and "KeyboardInterrupt" in err, err
    assert "resume to continue" in err, err
    assert stopped < 3.0, f"took {stopped:.1f} s to stop"
    assert not (out / "runs.arrow").exists()
    # The command line's status sees the finished runs; a resume finishes.
    status = subprocess.run([binary(), "status", str(out)], capture_output=True, text=True, check=True).stdout
    finished = int(re.search(r"(\d+)/64 runs finished", status).group(1))
    assert 0 < finished < 64, status
    c = despin.run(scenario, out_dir=out, resume=True, progress=False)
    assert c.runs.num_rows == 64
    subprocess.run([binary(), "run", str(scenario), "-o", str(tmp_path / "cli")], check=True, capture_output=True)
    assert (out / "runs.arrow").read_bytes() == (tmp_path / "cli" / "runs.arrow").read_bytes()


SIMULATE_INTERRUPT = """
import despin, sys, time
try:
    despin.simulate(despin.Scenario.from_file(sys.argv[1]), run=0)
except KeyboardInterrupt as e:
    # The run stopped with it: no CPU is spent on it afterwards.
    before = time.process_time()
    time.sleep(1.5)
    print(f"interrupted: {e}; cpu after {time.process_time() - before:.3f}", flush=True)
"""


def test_keyboard_interrupt_stops_a_simulate_too(tmp_path):
    # One run of 40 years: minutes of work, interrupted after a second.
    text = SMALL.replace("horizon_years = 0.055", "horizon_years = 40").replace("omega_deg_s = 2.0", "omega_deg_s = 30.0")
    scenario = tmp_path / "long.toml"
    scenario.write_text(text)
    child = subprocess.Popen([sys.executable, "-c", SIMULATE_INTERRUPT, str(scenario)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    sent = time.time()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=30)
    assert "interrupted: interrupted: run 0" in out, (out, err)
    cpu = float(out.rsplit("cpu after ", 1)[1])
    assert cpu < 0.3, f"the run went on after Ctrl-C: {cpu} s of CPU in 1.5 s"
    assert time.time() - sent < 5.0


def test_a_worker_panic_reaches_python_with_its_message():
    with pytest.raises(despin.RunFailure, match="internal error: a defect, said plainly"):
        despin._despin._worker_panic_for_tests("a defect, said plainly")


def test_help_reads_like_the_documentation():
    # docs/python.md's table gives despin.run's signature: the same
    # parameters, in order, with the same defaults, as the function has.
    import ast
    import inspect

    readme = (HERE.parents[1] / "docs" / "python.md").read_text()
    call = re.search(r"`c = (despin\.run\([^`]*\))`", readme).group(1)
    documented = ast.parse(call).body[0].value.keywords
    actual = [p for p in inspect.signature(despin.run).parameters.values() if p.name != "scenario"]
    assert [k.arg for k in documented] == [p.name for p in actual]
    for k, p in zip(documented, actual):
        if k.arg != "out_dir":  # the table writes DIR for it
            assert ast.literal_eval(k.value) == p.default, (k.arg, p.default)
    # Every keyword of run, sensitivity, extend and analyze is named in its docstring.
    for f in (despin.run, despin.sensitivity, despin.extend, despin.analyze):
        for name in inspect.signature(f).parameters:
            if name not in ("scenario", "out_dir", "runs", "draws_per_object"):
                assert f"``{name}``" in f.__doc__, (f.__name__, name)
    for name in despin.__all__:
        assert getattr(despin, name).__doc__, name


def test_the_envisat_example_gives_readmes_published_spin_down(tmp_path):
    # The example's own functions on the embedded scenario as README ran it
    # (32 runs of 30 days under IGRF-14 to degree 13, about 8 s on two
    # cores): README's 91.4 [73.6, 107.7] ms/day, to its printed digits.
    import importlib.util

    path = HERE.parents[1] / "examples" / "envisat_spin_down.py"
    spec = importlib.util.spec_from_file_location("envisat_spin_down", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    median, low, high, rates = example.spin_down(despin.Scenario.embedded("envisat"), tmp_path / "c")
    assert len(rates) == 32
    assert (round(median, 1), round(low, 1), round(high, 1)) == (91.4, 73.6, 107.7), (median, low, high)


def test_plot_draws_the_command_lines_figures(tmp_path, small):
    c = despin.run(small, out_dir=tmp_path / "c", progress=False)
    written = c.plot(format="svg")
    names = sorted(p.name for p in written)
    assert names == ["deceleration.svg", "final_omega.svg", "regimes.svg", "regimes_over_time.svg"]
    assert all(p.parent == tmp_path / "c" / "figures" for p in written)
    subprocess.run([binary(), "plot", str(tmp_path / "c"), "-o", str(tmp_path / "cli"), "--format", "svg"],
                   check=True, capture_output=True)
    for p in written:
        assert p.read_text() == (tmp_path / "cli" / p.name).read_text(), p.name
    # A run's figure, with its per-orbit envelopes, beside the trajectory.
    subprocess.run(
        [binary(), "simulate", str(small), "--run", "1", "-o", str(tmp_path / "t.arrow"),
         "--orbits", str(tmp_path / "o.arrow")],
        check=True, capture_output=True,
    )
    (png,) = despin.plot(tmp_path / "t.arrow", orbits=tmp_path / "o.arrow")
    assert png == tmp_path / "t.png" and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(despin.CampaignError, match="no such file or directory"):
        despin.plot(tmp_path / "missing.arrow")
    with pytest.raises(despin.CampaignError, match="orbits= goes with a trajectory file"):
        despin.plot(tmp_path / "c", orbits=tmp_path / "o.arrow")
    with pytest.raises(ValueError, match='format="jpeg"'):
        despin.plot(tmp_path / "c", format="jpeg")


def test_a_regime_map_is_the_command_lines(tmp_path, small):
    c = despin.run(small, out_dir=tmp_path / "c", progress=False)
    x, y = "body.magnetic_tensor.scale_s_m4", "body.residual_moment.direction.z"
    table, figures = c.regime_map(x, y, format="svg")
    assert [p.name for p in figures] == ["regime_map.svg"]
    assert set(table.column("factor_x").to_pylist()) == {x}
    # Two levels of F by two moment directions: four cells, every run in one.
    first = table.column("regime")[0].as_py()
    cells = [r for r in table.to_pylist() if r["regime"] == first]
    assert len(cells) == 4 and sum(r["runs"] for r in cells) == c.runs.num_rows
    assert sorted({r["x"] for r in cells}) == [312500.0, 625000.0]
    subprocess.run([binary(), "plot", str(tmp_path / "c"), "--map", f"{x},{y}", "-o", str(tmp_path / "cli"),
                    "--format", "svg"], check=True, capture_output=True)
    assert figures[0].read_text() == (tmp_path / "cli" / "regime_map.svg").read_text()
    with pytest.raises(despin.CampaignError, match="no factor column orbit.nope"):
        c.regime_map(x, "orbit.nope")


def test_field_is_the_command_lines(tmp_path):
    out = subprocess.run(
        [binary(), "field", "--epoch", "2013-06-01T00:00:00Z", "--lat", "51.5", "--lon", "-0.1",
         "--alt-km", "770", "--json"],
        check=True, capture_output=True, text=True,
    ).stdout
    cli = json.loads(out)
    f = despin.field("2013-06-01T00:00:00Z", 51.5, -0.1, 770)
    for key in ["north_nt", "east_nt", "down_nt", "total_nt"]:
        assert f[key] == pytest.approx(cli[key], rel=1e-12), key
    for ours, theirs in zip(f["gradient_nt_per_km"], cli["gradient_nt_per_km"]):
        assert ours == pytest.approx(theirs, rel=1e-9)
    # The dipole at the equator points north, with mu_0 mu_E / (4 pi r^3)
    # there (docs/model.md's mu_0 = 1.257e-6, mu_E = 7.94e22 A m^2).
    d = despin.field("2013-06-01T00:00:00Z", 0.0, 0.0, 0.0, model="dipole")
    assert d["down_nt"] == pytest.approx(0.0, abs=1e-6) and d["east_nt"] == pytest.approx(0.0, abs=1e-6)
    mu0_over_4pi, mu_e, r = 1.257e-6 / (4 * 3.141592653589793), 7.94e22, 6371.2e3
    assert d["north_nt"] == pytest.approx(mu0_over_4pi * mu_e / r**3 * 1e9, rel=1e-9)
    # After 2030 the field is the 2030 model, held, and says so.
    end, later = despin.field("2030-01-01", 10.0, 20.0, 700), despin.field("2041-06-01", 10.0, 20.0, 700)
    assert later["held_at_model_end"] and not end["held_at_model_end"] and not f["held_at_model_end"]
    assert later["north_nt"] == end["north_nt"] and later["down_nt"] == end["down_nt"]
    with pytest.raises(ValueError, match="lat_deg 95"):
        despin.field("2013-06-01T00:00:00Z", 95.0, 0.0, 770)
    with pytest.raises(ValueError, match='model="sun"'):
        despin.field("2013-06-01T00:00:00Z", 0.0, 0.0, 770, model="sun")


def test_a_morris_screening_is_salibs_on_the_same_runs(tmp_path):
    """morris.arrow's mu, mu* and sigma are SALib's morris.analyze on the
    runs' factor values and outputs, read from runs.arrow alone."""
    import numpy as np
    from SALib.analyze import morris as salib_morris

    text = SMALL.replace('design = "factorial"', 'design = "morris"\ntrajectories = 10\nlevels = 4')
    text = text.replace("{ levels = [312500, 625000] }", "{ uniform = [312500, 625000] }")
    text = text.replace("magnitude_a_m2 = 20", "magnitude_a_m2 = { uniform = [0, 40] }")
    text = text.replace('direction = { levels = ["x", "z"] }', 'direction = "x"')
    text = text.replace("direction = { fibonacci = 4 }", "direction = { rho_deg = 30, sigma_deg = 40 }")
    text = text.replace("omega_deg_s = 2.0", "omega_deg_s = { uniform = [1.5, 3.0] }")
    c = despin.run(despin.Scenario.from_text(text), out_dir=tmp_path / "m", progress=False)
    runs, screening = c.runs, c.morris
    assert screening is not None
    inputs = ["body.magnetic_tensor.scale_s_m4", "body.residual_moment.magnitude_a_m2", "initial.omega_deg_s"]
    k = len(inputs)
    assert runs.num_rows == 10 * (k + 1)
    assert runs.column("morris_step").to_pylist()[: k + 1] == list(range(k + 1))
    moved = runs.column("morris_input").to_pylist()
    assert moved[0] is None and sorted(moved[1 : k + 1]) == sorted(inputs)
    # SALib's problem over the same inputs; X the factor columns in run order.
    problem = {"num_vars": k, "names": inputs, "bounds": [[0, 1]] * k}
    x = np.column_stack([np.asarray(runs.column(name).to_pylist(), dtype=float) for name in inputs])
    for output in ["final_omega_mean", "deceleration_efold_days"]:
        y = np.asarray(runs.column(output).to_pylist(), dtype=float)
        si = salib_morris.analyze(problem, x, y, num_levels=4, num_resamples=200, seed=1)
        rows = {r["factor"]: r for r in screening.to_pylist() if r["output"] == output}
        assert set(rows) == set(inputs), rows.keys()
        for i, name in enumerate(inputs):
            r = rows[name]
            assert r["n"] == 10
            assert np.isclose(r["mu"], si["mu"][i], rtol=1e-9, atol=1e-12), (output, name, r, si["mu"][i])
            assert np.isclose(r["mu_star"], si["mu_star"][i], rtol=1e-9, atol=1e-12), (output, name)
            assert np.isclose(r["sigma"], si["sigma"][i], rtol=1e-9, atol=1e-12), (output, name)
            # Our percentile interval and SALib's normal half-width agree
            # in size within what two bootstraps of 10 effects can.
            width = r["mu_star_high"] - r["mu_star_low"]
            assert 0.3 * 2 * si["mu_star_conf"][i] <= width <= 3 * 2 * si["mu_star_conf"][i] + 1e-12, (output, name)
    # `despin analyze` writes the same morris.arrow from runs.arrow alone.
    before = (tmp_path / "m" / "morris.arrow").read_bytes()
    subprocess.run([binary(), "analyze", str(tmp_path / "m")], check=True, capture_output=True)
    assert (tmp_path / "m" / "morris.arrow").read_bytes() == before


def test_the_braking_levels_example_reads_crossings_and_kaplan_meier_quartiles():
    # Its two estimators against known answers: the crossing of an exact
    # exponential decay, read between samples, and the Kaplan-Meier
    # quantiles of a sample with a censored time.
    import importlib.util

    path = HERE.parents[1] / "examples" / "braking_levels.py"
    spec = importlib.util.spec_from_file_location("braking_levels", path)
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    days = [2.0 * i for i in range(200)]
    ratio = [30.0 * math.exp(-d / 100.0) for d in days]
    # 30 exp(-t / 100) = 10 at t = 100 ln 3 = 109.86, between samples.
    assert abs(example.crossing(days, ratio, 10.0) - 100.0 * math.log(3.0)) < 1e-9
    assert example.crossing(days, ratio, 0.1) is None
    # Four events and one run censored at the horizon: S falls by 1/5 at
    # each event, so 1 - S is 0.2, 0.4, 0.6, 0.8, and reaches 0.25 at the
    # second, 0.5 at the third and 0.75 at the fourth.
    times = [10.0, 20.0, None, 30.0, 40.0]
    assert example.km_quantiles(times, 50.0) == [20.0, 30.0, 40.0]
    # A run censored before the events leaves the risk set: of the two
    # left, the first event halves S (2/3 had the censored run counted).
    assert example.km_quantiles([None, 10.0, 20.0], 5.0, (0.5,)) == [10.0]
