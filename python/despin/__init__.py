"""despin: how defunct satellites end up rotating.

The Python package over the same Rust library as the ``despin`` command
line: expand a scenario, integrate one run or a whole campaign, and get the
results as ``pyarrow.Table`` objects, which cross from Rust without a copy
(the Arrow C data interface) and go on to pandas (``t.to_pandas()``) or
polars (``polars.from_arrow(t)``).

    >>> import despin
    >>> c = despin.run("quick")              # as `despin run quick`
    >>> c.regimes                             # regimes.arrow, as a pyarrow.Table
    >>> traj = despin.simulate("typical-sso")

A scenario argument is a :class:`Scenario`, the name of an embedded
scenario (see :func:`scenarios`) or the path of a scenario file. The model,
the scenario format and the tables' columns are described in the
repository's README.md and docs/.
"""

import operator
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

from . import _despin
from ._errors import CampaignError, DespinError, RunFailure, ScenarioError

__version__: str = _despin.__version__

__all__ = [
    "Campaign",
    "CampaignError",
    "DespinError",
    "RunFailure",
    "Scenario",
    "ScenarioError",
    "analyze",
    "extend",
    "field",
    "open_campaign",
    "plot",
    "run",
    "scenarios",
    "sensitivity",
    "simulate",
]

#: The aggregate tables of a campaign, by attribute (file name without extension).
TABLES = (
    "regimes",
    "regimes_over_time",
    "deceleration",
    "final_regime_times",
    "cross_table",
    "rank_correlations",
    "population",
)


def scenarios() -> List[Dict[str, Any]]:
    """The embedded scenarios: a list of dicts with ``name``,
    ``description`` and ``runs`` (the runs its design expands into), in the
    order of ``despin scenarios``."""
    return _despin.scenarios()


class Scenario:
    """A scenario, parsed and checked: every run of its design is valid.

    Make one with :meth:`embedded`, :meth:`from_file` or :meth:`from_text`;
    a scenario that cannot be read raises :class:`ScenarioError` with the
    file, line and key at fault.
    """

    __slots__ = ("_native",)

    def __init__(self, native: "_despin.Scenario"):
        if not isinstance(native, _despin.Scenario):
            # `Scenario("quick")` or `Scenario(text)` failed later, as an
            # AttributeError of a str.
            raise TypeError(
                f"Scenario({native!r:.40}) is not how a scenario is made: use Scenario.embedded(name), "
                "Scenario.from_file(path) or Scenario.from_text(text)"
            )
        self._native = native

    @classmethod
    def embedded(cls, name: str) -> "Scenario":
        """The embedded scenario ``name`` (``despin.scenarios()`` lists them)."""
        return cls(_despin.Scenario.embedded(name))

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Scenario":
        """The scenario file at ``path`` (TOML, README's format)."""
        return cls(_despin.Scenario.from_file(os.fspath(path)))

    @classmethod
    def from_text(cls, text: str, source: str = "<text>") -> "Scenario":
        """A scenario from its TOML text; ``source`` names it in messages."""
        return cls(_despin.Scenario.from_text(text, source))

    @property
    def name(self) -> str:
        """The scenario's ``name``."""
        return self._native.name

    @property
    def description(self) -> str:
        """The scenario's ``description`` (empty if none)."""
        return self._native.description

    @property
    def runs(self) -> int:
        """The number of runs its design expands into."""
        return self._native.runs

    @property
    def seed(self) -> int:
        """The campaign seed (every run's seed derives from it and the run index)."""
        return self._native.seed

    @property
    def text(self) -> str:
        """The exact text, as every output file's ``despin.scenario`` metadata holds it."""
        return self._native.text

    @property
    def source(self) -> str:
        """Where it came from: a path, ``embedded:NAME`` or ``<text>``."""
        return self._native.source

    def expand(self):
        """Every run's parameters without running any, as a pyarrow.Table:
        runs.arrow's columns up to ``horizon_days`` (``run_id``, ``seed``,
        ``group``, the design position, the inputs) and the factor columns
        (the value of every factor the design varies, under its dotted key)."""
        return self._native.expand()

    def __repr__(self) -> str:
        return f"Scenario({self.name!r}, runs={self.runs}, seed={self.seed}, source={self.source!r})"


ScenarioLike = Union[Scenario, str, "os.PathLike[str]"]


def _scenario(scenario: ScenarioLike) -> Scenario:
    """A Scenario from a Scenario, a path (if a file is there) or an embedded name."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, os.PathLike) or (isinstance(scenario, str) and os.path.isfile(scenario)):
        return Scenario.from_file(scenario)
    if isinstance(scenario, str):
        return Scenario.embedded(scenario)
    raise TypeError(f"a scenario is a despin.Scenario, an embedded name or a path, not {type(scenario).__name__}")


def simulate(scenario: ScenarioLike, run: int = 0, orbits: bool = False, torques: bool = False):
    """Integrates one run of a scenario's design with its full trajectory,
    as ``despin simulate SCENARIO --run RUN`` does (the same steps, so the
    same trajectory, as that run in a campaign).

    Returns a pyarrow.Table with trajectory.arrow's columns (``t_days``,
    ``omega_ratio``, ``rho_deg``, ``sigma_deg``, ``theta_deg``,
    ``delta_deg``, ``delta_m_deg``, ``kinetic_energy_j``,
    ``angular_momentum_nms``) and schema metadata (``despin.version``,
    ``despin.scenario``, ``despin.seed``, ``despin.run_id``,
    ``despin.regime``, ``despin.outcome``, ...); with ``orbits=True`` a
    tuple (trajectory, per-orbit statistics). A run that fails numerically
    is not an exception: the table holds it up to the failure and
    ``despin.outcome`` says why.

    With ``torques=True`` (``despin simulate --torques``) the trajectory
    also has each torque's body-axis components (``torque_gravity_gradient_x``
    ... ``torque_radiation_z``, N m), the attitude quaternion (``q_w`` ..
    ``q_z``), the unit vector to the Sun (``sun_x`` .. ``sun_z``) and the
    lit share ``sunlit``; the per-orbit table each torque's RMS over the
    orbit (``torque_eddy_rms``, ...).
    """
    trajectory, per_orbit, _failure = _despin.simulate(_scenario(scenario)._native, _count("run", run, 0), torques)
    return (trajectory, per_orbit) if orbits else trajectory


def _in_notebook() -> bool:
    try:
        from IPython import get_ipython  # type: ignore
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


class _NotebookBar:
    """A text bar updated in place in a notebook's output (no widgets needed)."""

    def __init__(self):
        from IPython.display import display  # type: ignore

        self._handle = display("despin: starting", display_id=True)

    def __call__(self, done: int, total: int, failed: int, summary: str) -> None:
        width = 30
        filled = width * done // max(total, 1)
        bar = "=" * filled + (">" if filled < width else "") + " " * max(width - filled - 1, 0)
        self._handle.update(f"despin [{bar}] {done}/{total} runs | {summary}")


def _progress(progress: bool) -> Tuple[str, Optional[Callable[[int, int, int, str], None]]]:
    """The progress mode for the native call: nothing, a bar in a notebook,
    or the command line's display (a bar on a terminal, lines otherwise)."""
    if not progress:
        return "silent", None
    if _in_notebook():
        return "shared", _NotebookBar()
    return "auto", None


def _count(name: str, value: Optional[int], least: int, none: str = "") -> Optional[int]:
    """A whole-number argument of at least ``least`` (None where ``none``
    says what None means), refused by name as a ValueError: a negative one
    raised an OverflowError from the native conversion, and threads=0 had
    meant all cores (the command line refuses --threads 0)."""
    if value is None and none:
        return None
    try:
        # Any integer (a numpy one too), not a float or a bool.
        whole = None if isinstance(value, bool) else operator.index(value)
    except TypeError:
        whole = None
    if whole is None or whole < least:
        also = f" ({none})" if none else ""
        raise ValueError(f"{name}={value!r}: must be a whole number of at least {least}{also}")
    return whole


def _threads(threads: Optional[int]) -> Optional[int]:
    """A worker count as the command line takes it: None (all cores) or at
    least 1."""
    return _count("threads", threads, 1, "None for all cores")


def _run(scenario, out_dir, threads, resume, shard, progress, format, sensitivity) -> "Campaign":
    """The native campaign call behind :func:`run` and :func:`sensitivity`,
    its refusals in Python's words (the command line's message says
    `--resume` where Python says `resume=True`), and its Campaign."""
    threads = _threads(threads)
    s = _scenario(scenario)
    out = _out_dir(out_dir)
    mode, callback = _progress(progress)
    with _in_pythons_words():
        _despin.run_campaign(s._native, os.fspath(out), threads, resume, shard, format, mode, callback, sensitivity)
    return Campaign(out)


class _in_pythons_words:
    """Re-raises a CampaignError in Python's words: the command line's
    message says ``--resume`` and ``-o`` where Python says ``resume=True``
    and ``out_dir``."""

    WORDS = [("add --resume", "pass resume=True"), ("--resume", "resume=True"),
             ("another -o", "another out_dir"), ("for -o", "for out_dir"),
             ("--draws-per-object N", "draws_per_object=N"), ("--runs N", "runs=N")]

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if kind is not None and issubclass(kind, CampaignError):
            message = str(value)
            for cli, python in self.WORDS:
                message = message.replace(cli, python)
            if message != str(value):
                raise CampaignError(message) from None
        return False


def _out_dir(out_dir) -> Path:
    if out_dir is None:
        return Path(tempfile.mkdtemp(prefix="despin-"))
    return Path(out_dir)


class Campaign:
    """A campaign directory's tables, read back as pyarrow.Tables.

    Attributes: ``out_dir`` (a Path), ``runs`` (runs.arrow: one row per
    run), ``regimes``, ``regimes_over_time``, ``deceleration``,
    ``final_regime_times``, ``cross_table``, ``rank_correlations`` and
    ``population`` (the aggregate tables; ``None`` when the campaign has
    none, as the command line writes no cross table for a design without
    named moment directions, and a population summary only for a
    population), and ``sensitivity`` (Borgonovo's delta of the final regime
    for any campaign of two or more drawn inputs, and a Saltelli campaign's
    Sobol' indices; else ``None``), and ``morris`` (a Morris campaign's
    screening: mu, mu_star and its interval, sigma per output and input;
    else ``None``). Every table keeps its schema metadata: the provenance
    (``despin.version``, ``despin.scenario``, ``despin.seed``).
    """

    def __init__(self, out_dir: Union[str, "os.PathLike[str]"]):
        self.out_dir = Path(out_dir)
        _despin.check_campaign(os.fspath(self.out_dir))
        self.runs = _despin.read_table(os.fspath(self.out_dir / "runs.arrow"))
        for name in TABLES + ("sensitivity", "morris"):
            setattr(self, name, self._table(name))

    def _table(self, name: str):
        for ext in ("arrow", "parquet"):
            path = self.out_dir / f"{name}.{ext}"
            if path.is_file():
                return _despin.read_table(os.fspath(path))
        return None

    def plot(self, out_dir: Union[None, str, "os.PathLike[str]"] = None, format: str = "png") -> List[Path]:
        """Draws the campaign's figures, as ``despin plot DIR`` does (the
        same files: regimes, regimes_over_time, deceleration, final_omega,
        and population or sensitivity where there are such tables), into
        ``out_dir`` (default: the campaign's ``figures/``), as ``"png"``,
        ``"svg"`` or ``"both"``. Returns the paths written; in a notebook,
        ``IPython.display.Image(path)`` shows one."""
        return plot(self.out_dir, out_dir=out_dir, format=format)

    def regime_map(
        self,
        x: str,
        y: str,
        out_dir: Union[None, str, "os.PathLike[str]"] = None,
        format: str = "png",
    ) -> Tuple["pyarrow.Table", List[Path]]:
        """Each final regime's probability over a grid of the factor
        columns ``x`` and ``y`` of runs.arrow (or of the inputs every run
        has: ``cell``, ``moment_x``, ``f_xx``, ...), as ``despin plot DIR --map
        X,Y`` makes it: writes DIR/regime_map.arrow and the figure
        ``regime_map`` (into ``out_dir``, default the campaign's
        ``figures/``), and returns ``(table, figures)``: regime_map.arrow
        (a row per cell and regime) and the figure paths. A factor the
        campaign does not have raises :class:`CampaignError` naming the
        ones it has."""
        written = [Path(p) for p in _despin.plot_map(
            os.fspath(self.out_dir), x, y, None if out_dir is None else os.fspath(out_dir), format
        )]
        return self._table("regime_map"), [p for p in written if p.suffix in (".png", ".svg")]

    def __repr__(self) -> str:
        return f"Campaign({os.fspath(self.out_dir)!r}, runs={self.runs.num_rows})"


def plot(
    path: Union[str, "os.PathLike[str]"],
    orbits: Union[None, str, "os.PathLike[str]"] = None,
    out_dir: Union[None, str, "os.PathLike[str]"] = None,
    format: str = "png",
) -> List[Path]:
    """Draws the figures of a campaign directory or of one run's trajectory
    file, as ``despin plot`` does, and returns the paths written. For a
    trajectory, ``orbits`` is its per-orbit statistics file (omega and the
    angles are then drawn per orbit, as envelopes); the figure goes beside
    the file unless ``out_dir`` says where. ``format``: ``"png"``,
    ``"svg"`` or ``"both"``. A path that is neither raises
    :class:`CampaignError`."""
    written = _despin.plot(
        os.fspath(path),
        None if orbits is None else os.fspath(orbits),
        None if out_dir is None else os.fspath(out_dir),
        format,
    )
    return [Path(p) for p in written]


def field(
    epoch: str,
    lat_deg: float,
    lon_deg: float,
    alt_km: float,
    model: str = "igrf",
    degree: int = 13,
) -> Dict[str, Any]:
    """The geomagnetic field at one point as the engine sees it, as
    ``despin field`` gives it: ``epoch`` in UTC (``"2013-06-01T00:00:00Z"``),
    geocentric latitude and east longitude in degrees, altitude above the
    6371.2 km sphere in km; ``model`` ``"igrf"`` (IGRF-14 to ``degree``) or
    ``"dipole"`` (the paper's centred dipole). Returns a dict: ``north_nt``,
    ``east_nt``, ``down_nt``, ``total_nt``, ``gradient_nt_per_km`` (rows:
    north, east, down of B; columns: along north, east, down) and
    ``held_at_model_end`` (after 2030, where IGRF-14 ends, the field is its
    2030 model, as a run holds it). A value out of range raises ValueError
    naming the argument."""
    return _despin.field(epoch, lat_deg, lon_deg, alt_km, model, _count("degree", degree, 1))


def run(
    scenario: ScenarioLike,
    out_dir: Union[None, str, "os.PathLike[str]"] = None,
    threads: Optional[int] = None,
    resume: bool = False,
    shard: Optional[str] = None,
    progress: bool = True,
    format: Optional[str] = None,
) -> Campaign:
    """Runs every run of a scenario (or of one shard) in parallel, exactly
    as ``despin run SCENARIO -o OUT_DIR`` does: the same files, and a
    byte-identical runs.arrow.

    - ``out_dir``: the campaign directory (default: a new temporary
      directory, kept so that it can be resumed; ``Campaign.out_dir``
      names it).
    - ``threads``: worker threads (default: all cores); every count gives
      the same bytes.
    - ``resume``: continue the campaign already in ``out_dir`` (nothing
      finished is redone); without it, a directory that holds a campaign
      is refused.
    - ``shard``: ``"K/N"``, only the runs whose index i has i mod N = K - 1
      (merge the shards with the command line's ``despin merge``).
    - ``progress``: a bar in a notebook, the command line's progress on a
      terminal (a line every 5% otherwise); nothing when False.
    - ``format``: the table files, ``"arrow"``, ``"parquet"`` or ``"both"``;
      None keeps the format the campaign remembers (arrow for a new one).

    The call releases the GIL. KeyboardInterrupt stops it within a second
    or two: every run finished is on disk, and ``run(..., out_dir=DIR,
    resume=True)`` continues. Returns the :class:`Campaign`. Raises
    :class:`ScenarioError` for a scenario that cannot be read,
    :class:`CampaignError` for a refused request (a resume of another
    campaign, say) and :class:`RunFailure` for a failure while running (a
    full disk); a run that fails numerically is a row with status
    ``failed`` and its reason, not an exception.
    """
    return _run(scenario, out_dir, threads, resume, shard, progress, format, False)


def sensitivity(
    scenario: ScenarioLike,
    out_dir: Union[None, str, "os.PathLike[str]"] = None,
    threads: Optional[int] = None,
    resume: bool = False,
    progress: bool = True,
    format: Optional[str] = None,
):
    """Runs a Saltelli scenario (``sampling.design = "saltelli"``) as
    :func:`run` does and estimates the Sobol' indices of its outputs, as
    ``despin sensitivity`` does. Returns ``(indices, campaign)``: the
    sensitivity table (``output``, ``factor``, ``s1``, ``s1_low``,
    ``s1_high``, ``st``, ``st_low``, ``st_high``, ``n``, ``s1_given``,
    ``s1_given_low``, ``s1_given_high``) and the :class:`Campaign`.
    ``out_dir``, ``threads``, ``resume``, ``progress`` and ``format`` are
    :func:`run`'s."""
    c = _run(scenario, out_dir, threads, resume, None, progress, format, True)
    return c.sensitivity, c


def extend(
    out_dir: Union[str, "os.PathLike[str]"],
    runs: Optional[int] = None,
    draws_per_object: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = True,
    format: Optional[str] = None,
) -> Campaign:
    """Grows a finished Monte Carlo (or Sobol') campaign to ``runs`` runs,
    or a population to ``draws_per_object``, as ``despin extend`` does:
    every finished run is kept, and the grown campaign is byte for byte the
    one run at that size from the start. A Sobol' design grows by powers of
    two; a factorial, Latin hypercube or saltelli design raises
    :class:`CampaignError` with the reason. Interrupted, it is continued by
    the same call. ``threads``, ``progress`` and ``format`` are
    :func:`run`'s (the format the campaign remembers unless given).
    Returns the :class:`Campaign`."""
    threads = _threads(threads)
    runs = _count("runs", runs, 1, "None to give draws_per_object")
    draws_per_object = _count("draws_per_object", draws_per_object, 1, "None to give runs")
    mode, callback = _progress(progress)
    with _in_pythons_words():
        _despin.extend_campaign(os.fspath(out_dir), runs, draws_per_object, threads, format, mode, callback)
    return Campaign(out_dir)


def open_campaign(out_dir: Union[str, "os.PathLike[str]"]) -> Campaign:
    """The tables of a finished campaign directory (from ``despin run``,
    ``despin merge`` or :func:`run`), read back without computing anything.
    A directory that is not a campaign, or whose runs.arrow is of another
    format, raises :class:`CampaignError`."""
    return Campaign(out_dir)


def analyze(out_dir: Union[str, "os.PathLike[str]"], format: Optional[str] = None) -> Campaign:
    """Recomputes a finished campaign's aggregate tables (and a Saltelli
    campaign's Sobol' indices) from its runs.arrow alone, as ``despin
    analyze`` does, and returns the :class:`Campaign`. ``format``: as for
    :func:`run` (None keeps the campaign's)."""
    _despin.analyze(os.fspath(out_dir), format)
    return Campaign(out_dir)
