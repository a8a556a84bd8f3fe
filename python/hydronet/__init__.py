"""hydronet from Python: hydraulic networks and hydro-pneumatic vehicle suspensions.

Every function is the library call `hydronet`'s command line makes, with the same files and
the same messages; a bad file raises `HydronetError` naming its file, line and column. The
calls release the GIL, so threads (or a thread pool) run several at once.

    import hydronet
    hydronet.validate("networks/dyno_strut.yaml")
    rec = hydronet.simulate("networks/dyno_strut.yaml", inputs="recordings/independent/strut_viscous_2k.csv")
    rec["piston.p"]          # numpy array, SI (Pa)
    rec.in_unit("piston.p")  # the same in the recording's unit (bar)
    rec.to_dataframe()       # pandas, columns "piston.p [bar]" as in the CSV (needs pandas)
    report = hydronet.diagnose("experiments/independent/strut_viscous_2k.yaml")  # a dict
"""

import json as _json
import os as _os

import numpy as _np

from . import _hydronet
from ._hydronet import HydronetError

__version__ = _hydronet.__version__
__all__ = [
    "HydronetError",
    "Recording",
    "validate",
    "solve",
    "simulate",
    "diagnose",
    "sweep",
    "sweep_runs",
    "sweep_run",
    "read_recording",
    "write_recording",
]


class Recording:
    """A time series of named channels: `time` (s) and per channel SI values and a unit.

    `rec[name]` is the SI array, `rec.units[name]` the unit text (`bar`), `rec.in_unit(name)`
    the values in that unit; `rec.to_dataframe()` a pandas DataFrame headed as hydronet's CSV.
    """

    def __init__(self, time, channels):
        self.time = _np.asarray(time, dtype=float)
        self._si = {}
        self.units = {}
        self._factors = {}
        for name, unit, factor, values in channels:
            self._si[name] = _np.asarray(values, dtype=float)
            self.units[name] = unit
            self._factors[name] = factor

    @classmethod
    def _from(cls, cols):
        time, channels = cols
        return cls(time, channels)

    @property
    def names(self):
        return list(self._si)

    def __getitem__(self, name):
        try:
            return self._si[name]
        except KeyError:
            raise KeyError(f"no channel `{name}` (channels: {', '.join(self._si)})") from None

    def __contains__(self, name):
        return name in self._si

    def __len__(self):
        return len(self.time)

    def in_unit(self, name):
        """The channel in its own unit (as the CSV file holds it)."""
        return self[name] / self._factors[name]

    def headers(self):
        """The CSV headers: `time [s]`, then `NAME [unit]` (a bare name when dimensionless)."""
        return ["time [s]"] + [f"{n} [{u}]" if u else n for n, u in self.units.items()]

    def to_dataframe(self, si=False):
        """A pandas DataFrame indexed by time; columns `NAME [unit]` in the units (or, with
        `si=True`, bare names in SI). Needs pandas."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Recording.to_dataframe needs pandas: pip install pandas") from e
        if si:
            data = {n: v for n, v in self._si.items()}
        else:
            data = {h: self.in_unit(n) for h, n in zip(self.headers()[1:], self._si)}
        return pd.DataFrame(data, index=pd.Index(self.time, name="time [s]"))

    def __repr__(self):
        span = f"{self.time[0]:g} to {self.time[-1]:g} s" if len(self.time) else "empty"
        return f"<hydronet.Recording {len(self.time)} samples, {span}, {len(self._si)} channels>"


def _path(p):
    return _os.fspath(p)


def validate(path):
    """Check a circuit, component, vehicle, road or experiment file as `hydronet validate`
    does; returns a summary dict (`kind`, `name`, counts) or raises `HydronetError`."""
    return _json.loads(_hydronet.validate(_path(path)))


def solve(path, set=()):
    """The steady state of a circuit (`hydronet solve --json`), `set` as `--set` ("NAME=VALUE")."""
    return _json.loads(_hydronet.solve(_path(path), list(set)))


def _columns(inputs):
    """Columns from a dict of arrays keyed like CSV headers (`time [s]` first), a pandas
    DataFrame with such columns (its index as the time when it has no time column), or a
    `Recording`."""
    if isinstance(inputs, Recording):
        return [(h, list(map(float, v))) for h, v in zip(inputs.headers(), [inputs.time] + [inputs.in_unit(n) for n in inputs.names])]
    try:
        import pandas as pd

        if isinstance(inputs, pd.DataFrame):
            cols = {str(c): inputs[c].to_numpy(dtype=float) for c in inputs.columns}
            if not any(k.split("[")[0].strip() in ("time", "t") for k in cols):
                name = inputs.index.name or "time [s]"
                cols = {name: inputs.index.to_numpy(dtype=float), **cols}
            inputs = cols
    except ImportError:  # pragma: no cover
        pass
    items = list(inputs.items())
    return [(str(k), [float(x) for x in _np.asarray(v, dtype=float)]) for k, v in items]


def simulate(path, inputs=None, signals=(), duration=None, dt=None, method=None, road=None, speed=None):
    """A time simulation, as `hydronet simulate`.

    A circuit: `inputs` a recording file (CSV or .mf4), a dict of arrays keyed like CSV
    headers (`{"time [s]": t, "strut.x [mm]": x}`), a DataFrame or a `Recording`; or
    `signals` as `--input` (`["sine:20mm:2Hz"]`) over `duration` (s, default 2) at `dt` (s,
    default 0.001). `method`: rk4, ab2, heun, euler or ros2 (default: rk4, ros2 where the
    circuit is compliant).
    A vehicle: `road` (a road file), `speed` (m/s), `duration` (s, default 6), `dt` (output
    interval, s, default 0.001).
    Returns a `Recording`.
    """
    kw = dict(duration=duration, dt=dt, method=method, speed=speed)
    if road is not None:
        kw["road"] = _path(road)
    if inputs is None:
        cols = _hydronet.simulate(_path(path), signals=list(signals), **kw)
    elif isinstance(inputs, (str, bytes, _os.PathLike)):
        cols = _hydronet.simulate(_path(path), inputs=_path(inputs), **kw)
    else:
        cols = _hydronet.simulate(_path(path), columns=_columns(inputs), **kw)
    return Recording._from(cols)


def diagnose(path):
    """Diagnose an experiment file (`hydronet diagnose --json`); the report as a dict."""
    return _json.loads(_hydronet.diagnose(_path(path)))


def sweep_runs(vehicle, params):
    """The runs of a parameter study (`params` as `--param`, e.g. `["friction_force=0N,2kN"]`):
    a list of [(parameter, value), ...], one per combination, in the CLI's order."""
    return _hydronet.sweep_runs(_path(vehicle), list(params))


def sweep_run(vehicle, road, params, run, duration="6 s"):
    """Run `run` (0-based) of the study: (header, row) of `sweep.csv`, the text the CLI writes.
    A module-level function, so Dask or Ray can ship it to worker processes."""
    return _hydronet.sweep_run(_path(vehicle), _path(road), list(params), int(run), str(duration))


def sweep(vehicle, road, params, duration="6 s", map=map):
    """A parameter study as `hydronet sweep`: a list of dict rows (`sweep.csv`'s columns, as
    text). `map` distributes the runs: the builtin (in this process), an executor's `map`, or
    e.g. `lambda f, *a: client.gather(client.map(f, *a))` for a Dask cluster."""
    n = len(sweep_runs(vehicle, params))
    k = range(n)
    rows = list(map(sweep_run, [vehicle] * n, [road] * n, [list(params)] * n, k, [duration] * n))
    return [dict(zip(h, r)) for h, r in rows]


def read_recording(path):
    """Read a recording file (CSV, or MDF4 for .mf4) as a `Recording` (values in SI)."""
    return Recording._from(_hydronet.read_recording(_path(path)))


def write_recording(path, recording):
    """Write a `Recording` (or a dict of arrays keyed like CSV headers) as CSV, or MDF4 for
    a path ending .mf4; atomically (a temporary file renamed over the target)."""
    _hydronet.write_recording(_path(path), _columns(recording))
