"""despin's exceptions. The native module raises these (by name), so that
they carry their fields and fit Python's hierarchy."""

from typing import Optional


class DespinError(Exception):
    """The base of every error despin raises (a KeyboardInterrupt aside)."""


class ScenarioError(DespinError, ValueError):
    """A scenario that cannot be read: bad TOML, an unknown or misspelt key,
    a non-physical value, an impossible inertia, a missing file or an
    unknown embedded name.

    ``str(e)`` is what the command line prints (``path:line: key: why``).
    Attributes: ``message`` (the why alone, without the path, line and
    key), ``path`` (the file as given, or ``embedded:NAME``, or
    ``<text>``), ``line`` (1-based, or None) and ``key`` (the full dotted
    key, such as ``body.inertia_kg_m2``, or None for a syntax error).
    """

    def __init__(self, text: str, path: Optional[str] = None, line: Optional[int] = None,
                 key: Optional[str] = None, message: Optional[str] = None):
        super().__init__(text)
        self.message = text if message is None else message
        self.path = path
        self.line = line
        self.key = key


class CampaignError(DespinError, ValueError):
    """A campaign request refused, with its reason: a resume of a directory
    that holds another campaign (another scenario, seed, shard or chunk
    size), a directory that already holds a campaign without resume=True,
    one that a live run is writing, or a directory that is not a campaign
    (no runs.arrow, or one of another format)."""

    @property
    def message(self) -> str:
        return str(self)


class RunFailure(DespinError, RuntimeError):
    """A failure while running that is not a run's own (a full disk, say).
    A run that fails numerically is not one: it is a row with status
    ``failed`` and its reason, as in the files."""

    @property
    def message(self) -> str:
        return str(self)
