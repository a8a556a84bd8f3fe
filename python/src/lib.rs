//! hydronet's Python bindings (the `hydronet._hydronet` extension module; the user-facing API,
//! with numpy arrays and pandas frames, is `python/hydronet/__init__.py`).
//!
//! **Owns:** the conversion between Python values and hydronet's inputs and outputs, and the
//! GIL: every call that loads, solves, simulates or diagnoses releases it (`Python::detach`),
//! so Python threads run beside it. **Must not:** hold any logic of its own: each function is
//! the library call the CLI makes, and an error is the CLI's message (file:line:column where
//! the problem has a place), raised as `hydronet.HydronetError`.
//!
//! Recordings cross the boundary as columns: `(time, [(name, unit, factor, values)])`, values
//! in SI and `factor` the unit's SI factor (`mm`: 0.001), so Python shows either. Reports and
//! solutions cross as JSON text, the same the CLI's `--json` writes.

use hydronet::recording::{parse_header, Channel, Recording};
use pyo3::prelude::*;
use std::path::{Path, PathBuf};

pyo3::create_exception!(
    _hydronet,
    HydronetError,
    pyo3::exceptions::PyValueError,
    "A hydronet input or run failed; the message names the file, line and column where the problem has one."
);

/// A recording as columns: the time, then per channel its name, unit, the unit's SI factor
/// and the SI values.
type Columns = (Vec<f64>, Vec<(String, String, f64, Vec<f64>)>);

fn to_columns(rec: Recording) -> Columns {
    let chans = rec
        .channels
        .into_iter()
        .map(|c| {
            let factor = c.unit_factor();
            (c.name, c.unit, factor, c.values)
        })
        .collect();
    (rec.time, chans)
}

/// A recording from columns headed as a CSV file's (`time [s]` first, then `PATH.quantity
/// [unit]`), values in those units; the same checks as a file's.
fn recording(cols: Vec<(String, Vec<f64>)>) -> Result<Recording, String> {
    let mut it = cols.into_iter();
    let Some((tname, time)) = it.next() else {
        return Err("inputs: no columns; give `time [s]` first, then `PATH.quantity [unit]` columns".into());
    };
    let (tn, tf, _, _) = parse_header(&tname).map_err(|e| format!("inputs: {e}"))?;
    if tn != "time" && tn != "t" {
        return Err(format!("inputs: the first column must be the time (`time [s]`), found `{tname}`"));
    }
    let time: Vec<f64> = time.iter().map(|t| t * tf).collect();
    let mut rec = Recording { time, channels: Vec::new() };
    for (head, values) in it {
        let (name, f, dim, unit) = parse_header(&head).map_err(|e| format!("inputs: {e}"))?;
        rec.channels.push(Channel { name, unit, dim, values: values.iter().map(|v| v * f).collect() });
    }
    rec.check().map_err(|e| format!("inputs: {e}"))?;
    Ok(rec)
}

fn fail(e: String) -> PyErr {
    HydronetError::new_err(e)
}

/// What `hydronet validate FILE` checks, for one file; a JSON summary (`kind`, `name` and
/// counts) or `HydronetError` with every problem located.
#[pyfunction]
fn validate(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    py.detach(|| validate_file(&path)).map_err(fail)
}

fn validate_file(f: &Path) -> Result<String, String> {
    use serde_json::json;
    let j = match hydronet::spec::file_kind(f) {
        Some("road") => {
            let r = hydronet::road::load_road(f).map_err(|r| r.to_string())?;
            json!({"kind": "road", "length_m": r.length()})
        }
        Some("experiment") => {
            let e = hydronet::diagnose::experiment::Experiment::load(f).map_err(|r| r.to_string())?;
            json!({"kind": "experiment", "name": e.name, "outputs": e.outputs.len(), "parameters": e.parameters.len()})
        }
        Some("component") => {
            let c = hydronet::model::load_component(f).map_err(|r| r.to_string())?;
            json!({"kind": "component", "name": c.name, "component_kind": c.kind.name})
        }
        Some("vehicle") => {
            let v = hydronet::vehicle::file::load_vehicle_checked(f).map_err(|r| r.to_string())?;
            let c = hydronet::vehicle::load_circuits(&v).map_err(|r| r.to_string())?;
            json!({"kind": "vehicle", "name": v.name, "mass_kg": v.total_mass(), "wheelbase_m": v.wheelbase,
                   "circuits": c.iter().map(|c| c.name.clone()).collect::<Vec<_>>()})
        }
        _ => {
            let c = hydronet::model::load_circuit(f).map_err(|r| r.to_string())?;
            json!({"kind": "circuit", "name": c.name, "nodes": c.nodes.len(), "branches": c.branches.len(),
                   "cylinders": c.cylinders.len()})
        }
    };
    Ok(j.to_string())
}

/// The steady state of a circuit (`hydronet solve FILE --json`), with `set` as the CLI's
/// `--set NAME=VALUE`.
#[pyfunction]
#[pyo3(signature = (path, set = Vec::new()))]
fn solve(py: Python<'_>, path: PathBuf, set: Vec<String>) -> PyResult<String> {
    py.detach(|| -> Result<String, String> {
        let circuit = hydronet::model::load_circuit(&path).map_err(|r| r.to_string())?;
        let mut solver =
            hydronet::network::CircuitSolver::new(&circuit).map_err(|e| format!("{}: {e}", path.display()))?;
        for s in &set {
            solver.op.set(&circuit, s).map_err(|e| format!("set {e}"))?;
        }
        let sol = solver.solve().map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(hydronet::solution::to_json(&circuit, &sol).to_string())
    })
    .map_err(fail)
}

/// A time simulation: a circuit driven by a recording (`inputs`, a file; or `columns`, CSV-style
/// headed arrays) or by synthetic signals (`signals` as the CLI's `--input`, over `duration`
/// at `dt`), or a vehicle over `road` at `speed` for `duration`.
#[pyfunction]
#[pyo3(signature = (path, inputs = None, columns = None, signals = Vec::new(), duration = None, dt = None, method = None, road = None, speed = None))]
#[allow(clippy::too_many_arguments)]
fn simulate(
    py: Python<'_>,
    path: PathBuf,
    inputs: Option<PathBuf>,
    columns: Option<Vec<(String, Vec<f64>)>>,
    signals: Vec<String>,
    duration: Option<f64>,
    dt: Option<f64>,
    method: Option<String>,
    road: Option<PathBuf>,
    speed: Option<f64>,
) -> PyResult<Columns> {
    py.detach(move || -> Result<Columns, String> {
        if hydronet::spec::file_kind(&path) == Some("vehicle") {
            let Some(road) = road else {
                return Err(format!("{}: a vehicle runs over a road: give road=\"roads/ramp.yaml\"", path.display()));
            };
            return simulate_vehicle(&path, &road, speed, duration, dt);
        }
        if road.is_some() || speed.is_some() {
            return Err(format!("{}: is a circuit; road and speed are for a vehicle file", path.display()));
        }
        let circuit = hydronet::model::load_circuit(&path).map_err(|r| r.to_string())?;
        let m = match &method {
            Some(m) => Some(
                hydronet::sim::Method::parse(m)
                    .ok_or_else(|| format!("method `{m}`: use rk4, ab2, heun, euler or ros2"))?,
            ),
            None => None,
        };
        let given = [inputs.is_some(), columns.is_some(), !signals.is_empty()].iter().filter(|&&g| g).count();
        if given > 1 {
            return Err("give one of inputs (a file), columns (arrays) or signals".into());
        }
        let rec = match (inputs, columns) {
            (Some(p), _) => Some(Recording::read(&p).map_err(|e| e.to_string())?),
            (None, Some(c)) => Some(recording(c)?),
            (None, None) => None,
        };
        let (drive, times) = match rec {
            Some(rec) => {
                let (drive, _unused) = hydronet::sim::drive_from_recording(&circuit, &rec)?;
                (drive, rec.time)
            }
            None => {
                let d = duration.unwrap_or(2.0);
                let h = dt.unwrap_or(1e-3);
                if !(d > 0.0 && h > 0.0 && h <= d) {
                    return Err("duration and dt must be positive, dt at most duration".into());
                }
                hydronet::limits::check_output((d / h).round() + 1.0, 1, &format!("duration {d} s at dt {h} s"))?;
                (hydronet::sim::drive_from_specs(&circuit, &signals, d)?, hydronet::sim::uniform_times(d, h))
            }
        };
        let opts = hydronet::sim::SimOptions {
            method: m.unwrap_or(hydronet::sim::Method::Rk4),
            auto_implicit: m.is_none(),
            ..Default::default()
        };
        let res = hydronet::sim::simulate(&circuit, &drive, &times, opts, None)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(to_columns(res.recording))
    })
    .map_err(fail)
}

fn simulate_vehicle(
    path: &Path,
    road_file: &Path,
    speed: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
) -> Result<Columns, String> {
    let mut data = hydronet::vehicle::file::load_vehicle_checked(path).map_err(|r| r.to_string())?;
    if let Some(s) = speed {
        data.speed = s;
    }
    let road = hydronet::road::load_road(road_file).map_err(|r| r.to_string())?;
    let opts = hydronet::vehicle::run::RunOptions {
        duration: duration.unwrap_or(6.0),
        output_interval: dt.unwrap_or(1e-3),
        ..Default::default()
    };
    let model = hydronet::vehicle::run::prepare(data, road.as_ref())?;
    let res = hydronet::vehicle::run::run(&model, road.as_ref(), &opts, &mut |_| {})?;
    Ok(to_columns(res.recording))
}

/// Diagnose an experiment file (`hydronet diagnose EXPERIMENT --json`): the report as JSON.
#[pyfunction]
fn diagnose(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    py.detach(|| -> Result<String, String> {
        let exp = hydronet::diagnose::experiment::Experiment::load(&path).map_err(|r| r.to_string())?;
        let model = exp.model()?;
        let d = hydronet::diagnose::diagnose(&exp, model.as_ref(), &hydronet::diagnose::Options::default())?;
        Ok(d.report.json())
    })
    .map_err(fail)
}

/// The runs of a parameter study (`hydronet sweep --param ...`): every combination of the
/// values, each as (parameter, value) pairs; every value is checked on the vehicle first.
#[pyfunction]
fn sweep_runs(py: Python<'_>, vehicle: PathBuf, params: Vec<String>) -> PyResult<Vec<Vec<(String, String)>>> {
    py.detach(|| -> Result<_, String> {
        use hydronet::vehicle::study;
        let data = hydronet::vehicle::file::load_vehicle_checked(&vehicle).map_err(|r| r.to_string())?;
        let axes = params.iter().map(|p| study::parse_axis(p)).collect::<Result<Vec<_>, _>>()?;
        let combos = study::combinations(&axes);
        study::check_values(&data, &combos)?;
        Ok(combos)
    })
    .map_err(fail)
}

/// Run `run` (0-based) of a parameter study over `road` for `duration` (text with a unit, as
/// `--duration`): `sweep.csv`'s header and this run's row, the same text the CLI writes.
#[pyfunction]
#[pyo3(signature = (vehicle, road, params, run, duration = "6 s".to_string()))]
fn sweep_run(
    py: Python<'_>,
    vehicle: PathBuf,
    road: PathBuf,
    params: Vec<String>,
    run: usize,
    duration: String,
) -> PyResult<(Vec<String>, Vec<String>)> {
    py.detach(|| -> Result<_, String> {
        use hydronet::vehicle::study;
        let data = hydronet::vehicle::file::load_vehicle_checked(&vehicle).map_err(|r| r.to_string())?;
        let road = hydronet::road::load_road(&road).map_err(|r| r.to_string())?;
        let axes = params.iter().map(|p| study::parse_axis(p)).collect::<Result<Vec<_>, _>>()?;
        let combos = study::combinations(&axes);
        let values = combos.get(run).cloned().ok_or_else(|| {
            format!("run {run}: the study has {} runs (0 to {})", combos.len(), combos.len().saturating_sub(1))
        })?;
        let d = hydronet::units::parse_as(&duration, hydronet::units::Dim::TIME)
            .map_err(|e| format!("duration: {e}; {}", e.help()))?;
        if !(d > 0.0) {
            return Err("duration must be positive".into());
        }
        let opts = hydronet::vehicle::run::RunOptions { duration: d, ..Default::default() };
        let case = study::run_case(&data, road.as_ref(), values, &opts)?;
        let names: Vec<String> = axes.iter().map(|a| a.0.clone()).collect();
        Ok((study::csv_header(&names), study::csv_row(&case)))
    })
    .map_err(fail)
}

/// Read a recording file (CSV or MDF4) as columns.
#[pyfunction]
fn read_recording(py: Python<'_>, path: PathBuf) -> PyResult<Columns> {
    py.detach(|| Recording::read(&path).map(to_columns).map_err(|e| e.to_string())).map_err(fail)
}

/// Write columns (CSV-style headers, values in those units) as a recording file: `.csv`, or
/// MDF4 for `.mf4`; written to a temporary file and renamed.
#[pyfunction]
fn write_recording(py: Python<'_>, path: PathBuf, columns: Vec<(String, Vec<f64>)>) -> PyResult<()> {
    py.detach(|| {
        let rec = recording(columns)?;
        rec.write(&path).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
    })
    .map_err(fail)
}

#[pymodule]
fn _hydronet(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HydronetError", m.py().get_type::<HydronetError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(diagnose, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_runs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_run, m)?)?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(write_recording, m)?)?;
    Ok(())
}
