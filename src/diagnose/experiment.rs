//! Experiment files (`experiments/*.yaml`): which model, which recording, which channels
//! drive it and which are compared, each output's sensor model, the uncertain parameters, and
//! the estimation/validation split.
//!
//! **Owns:** reading an experiment file with located errors (through [`crate::spec::tree`]
//! and [`crate::spec::report`]), values with units (through [`crate::units`]), and loading
//! its recordings.
//! **Must not:** simulate or fit.
//!
//! # Format
//! ```yaml
//! experiment: corner_polytropic            # name
//! description: free text
//! model:
//!   circuit: ../networks/ginaf_front_corner.yaml   # relative to this file
//!   # or a vehicle over a road: vehicle: ../vehicles/ginaf_dakar_2008.yaml,
//!   #   road: ../roads/ramp.yaml, speed: 77 km/h
//!   set:                                   # optional: settings on top of the file
//!     manifold.compression.prv4.overshoot: false
//! recording: ../recordings/corner_polytropic.csv
//! drive: [cylinder.x]                      # optional: default every channel the model reads
//! outputs:                                 # channels compared with the simulation
//!   piston.p: { gain: free, offset: free } # concealed: an undisclosed scale factor
//!   cylinder.F: { gain: 1, offset: free, noise: 0.1 kN }   # gain known, zero drifts
//! parameters:                              # uncertain, calibrated with the sensors
//!   manifold.accumulator_hose.friction_scale: { min: 0.5, max: 2 }
//! split: { validation_from: 2 s }          # or `validation: OTHER_RECORDING.csv`
//! effects: all                             # optional: or a list of catalogue ids
//! ```
//! `gain` is `free` or a number (default 1), `offset` is `free` or a value in the channel's
//! unit (default 0), `noise` the sensor's noise standard deviation (default: estimated from
//! the data, see [`super::regimes::noise_floor`]). A given gain or offset is a calibration:
//! a sensor effect may move it only within `gain_tolerance` (relative, default 0.02) and
//! `offset_tolerance` (in the channel's unit, default 1 % of its measured range), so that a
//! calibrated sensor cannot soak up physics. `saturation: { min: .., max: .. }` gives known
//! clip levels (the `sensor_saturation` effect fits them otherwise).

use super::model::Setting;
use crate::recording::Recording;
use crate::spec::report::Report;
use crate::spec::tree::{self, Loc, Node, Value};
use crate::units::{parse_as, parse_quantity, Dim};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A sensor model: measured = gain * simulated + offset + noise.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Channel name (`FL.accumulator.p`).
    pub name: String,
    /// `None`: free (calibrated); otherwise fixed.
    pub gain: Option<f64>,
    pub offset: Option<f64>,
    /// Noise standard deviation, SI (`None`: from the data).
    pub noise: Option<f64>,
    /// How far a sensor effect may move a calibrated (given) gain, relative (default 2 %).
    pub gain_tolerance: f64,
    /// How far a sensor effect may move a calibrated offset, SI (`None`: 1 % of the
    /// channel's measured range).
    pub offset_tolerance: Option<f64>,
    /// Known clip levels `(min, max)` of the sensor, SI (`None`: it does not saturate).
    pub clip: Option<(f64, f64)>,
    /// Set by the diagnosis: the gain or offset is free within this band (a sensor effect on
    /// a calibrated sensor), and the clip levels are fitted.
    pub gain_bounds: Option<(f64, f64)>,
    pub offset_bounds: Option<(f64, f64)>,
    pub clip_free: bool,
}

impl Output {
    /// A sensor with gain 1 and offset 0, calibrated.
    pub fn calibrated(name: impl Into<String>) -> Output {
        Output {
            name: name.into(),
            gain: Some(1.0),
            offset: Some(0.0),
            noise: None,
            gain_tolerance: super::calibrate::DEFAULT_GAIN_TOLERANCE,
            offset_tolerance: None,
            clip: None,
            gain_bounds: None,
            offset_bounds: None,
            clip_free: false,
        }
    }
}

/// An uncertain parameter of the baseline, with bounds (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct Uncertain {
    pub name: String,
    pub min: f64,
    pub max: f64,
}

/// The held-out part.
#[derive(Clone, Debug, PartialEq)]
pub enum Validation {
    /// Samples at and after this time validate.
    From(f64),
    /// A second recording validates (the whole first one estimates).
    Recording { path: PathBuf, recording: Recording },
}

/// An experiment, read and checked.
#[derive(Clone, Debug)]
pub struct Experiment {
    pub name: String,
    pub description: String,
    pub path: PathBuf,
    /// The model file: a circuit, or a vehicle (then `road` is set).
    pub circuit: PathBuf,
    /// A vehicle experiment's road file and speed (`model: { vehicle: V.yaml, road: R.yaml,
    /// speed: 77 km/h }`; the speed defaults to the vehicle file's).
    pub road: Option<PathBuf>,
    pub speed: Option<f64>,
    /// Baseline settings from `model.set`.
    pub settings: Vec<Setting>,
    pub recording_path: PathBuf,
    pub recording: Recording,
    pub drive: Option<Vec<String>>,
    pub outputs: Vec<Output>,
    pub parameters: Vec<Uncertain>,
    pub validation: Validation,
    /// Catalogue ids to consider (`None`: all).
    pub effects: Option<Vec<String>>,
}

const KEYS: &[&str] = &[
    "experiment",
    "description",
    "model",
    "recording",
    "drive",
    "outputs",
    "parameters",
    "split",
    "validation",
    "effects",
];

fn number_or_free(n: &Node, dim: Dim, what: &str, r: &mut Report) -> Option<Option<f64>> {
    match &n.value {
        Value::String(s) if s.trim() == "free" => Some(None),
        Value::Number(x) => Some(Some(*x)),
        Value::String(s) => match parse_as(s, dim) {
            Ok(v) => Some(Some(v)),
            Err(e) => {
                r.error(&n.loc, format!("{what}: {e}"), format!("write `free` or a value; {}", e.help()));
                None
            }
        },
        other => {
            r.error(
                &n.loc,
                format!("{what} must be `free` or a value, found {}", other.type_name()),
                "write `free` or e.g. `1`",
            );
            None
        }
    }
}

fn quantity(n: &Node, what: &str, r: &mut Report) -> Option<f64> {
    match &n.value {
        Value::Number(x) => Some(*x),
        Value::String(s) => match parse_quantity(s) {
            Ok(q) => Some(q.value),
            Err(e) => {
                r.error(&n.loc, format!("{what}: {e}"), e.help());
                None
            }
        },
        other => {
            r.error(
                &n.loc,
                format!("{what} must be a value, found {}", other.type_name()),
                "write e.g. `1.2` or `40 bar`",
            );
            None
        }
    }
}

/// A value of a given dimension (through the shared reader: located, wrong dimensions named).
fn quantity_dim(n: &Node, dim: Dim, what: &str, r: &mut Report) -> Option<f64> {
    crate::model::params::read_quantity(n, dim, what, r)
}

fn read_recording(base: &Path, n: &Node, what: &str, r: &mut Report) -> Option<(PathBuf, Recording)> {
    let Some(p) = n.as_str() else {
        r.error(&n.loc, format!("{what} must be a file path"), "write e.g. `../recordings/case.csv`");
        return None;
    };
    let path = base.join(p);
    match Recording::read(&path) {
        Ok(rec) => Some((path, rec)),
        Err(e) => {
            r.error(&n.loc, format!("{what}: {e}"), "check the path; it is relative to the experiment file");
            None
        }
    }
}

/// The experiment's uncertain parameters and drive channels checked against its circuit.
fn check_against_circuit(
    model: &super::model::CircuitModel,
    parameters: &[Uncertain],
    locs: &[Loc],
    drive: &[(String, Loc)],
    rec: Option<(&Path, &Recording)>,
    r: &mut Report,
) {
    use super::model::Model;
    let Ok(c) = model.build(&[]) else { return };
    for (u, loc) in parameters.iter().zip(locs) {
        if let Err(e) = model.parameter(&u.name) {
            let help = match u.name.rsplit_once('.') {
                Some((item, _)) => super::model::fields_help(&c, item),
                None => "write `ITEM.FIELD`, e.g. `upper_tank.height`".to_string(),
            };
            r.error(loc, format!("uncertain parameter `{}`: {e}", u.name), help);
            continue;
        }
        if let Some((lo, hi)) = model.bounds(&u.name) {
            if u.max < lo || u.min > hi {
                r.error(loc, format!("uncertain parameter `{}`: its range {} to {} lies outside the field's physical range {lo} to {hi} (SI)", u.name, u.min, u.max), "give `min` and `max` (SI, or with units) inside the physical range");
            }
        }
    }
    for (name, loc) in drive {
        if let Some((path, rc)) = rec {
            if rc.channel(name).is_none() {
                let help = match crate::spec::report::closest(name, rc.channels.iter().map(|c| c.name.as_str())) {
                    Some(cl) => format!("did you mean `{cl}`?"),
                    None => "name a channel of the recording".into(),
                };
                r.error(loc, format!("drive channel `{name}` is not a channel of `{}`", path.display()), help);
                continue;
            }
        }
        match crate::sim::drive::drive_target(&c, name) {
            Ok(Some(_)) => {}
            Ok(None) => r.error(loc, format!("drive channel `{name}` names no field of the circuit that can be driven"), "drive `CYL.x`, `CYL.v`, `VALVE.current`, `PUMP.flow` or `BOUNDARY.pressure`"),
            Err(e) => r.error(loc, format!("drive channel {e}"), "drive `CYL.x`, `CYL.v`, `VALVE.current`, `PUMP.flow` or `BOUNDARY.pressure`; make a fixed field an uncertain parameter instead"),
        }
    }
}

impl Experiment {
    /// The model the experiment diagnoses: the vehicle on its road when it names one, else
    /// the circuit (what `hydronet diagnose` and the Python package run).
    pub fn model(&self) -> Result<Box<dyn super::model::Model>, String> {
        Ok(match &self.road {
            Some(road) => {
                let v = crate::vehicle::load_vehicle(&self.circuit).map_err(|r| r.to_string())?;
                let rd = crate::road::load_road(road).map_err(|r| r.to_string())?;
                Box::new(crate::vehicle::diagnose::VehicleDiagModel::new(
                    v,
                    rd,
                    road.clone(),
                    self.speed,
                    self.settings.clone(),
                )?)
            }
            None => Box::new(super::model::CircuitModel::load(&self.circuit, self.settings.clone())?),
        })
    }

    /// Read an experiment file and its recordings; every problem is reported at once.
    pub fn load(path: &Path) -> Result<Experiment, Report> {
        let mut r = Report::new();
        let file: Arc<str> = Arc::from(path.display().to_string());
        let text = match crate::limits::read_text(path) {
            Ok(t) => t,
            Err(e) => {
                r.error_no_source(&file, format!("cannot read `{}`: {e}", path.display()), "check the path");
                return Err(r);
            }
        };
        r.add_source(&file, &text);
        let root = match tree::parse(&file, &text) {
            Ok(n) => n,
            Err(e) => {
                r.error(&Loc::new(&file, e.line, e.column), e.message, "fix the YAML syntax");
                return Err(r);
            }
        };
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let Some(map) = root.as_map() else {
            r.error(&root.loc, "an experiment file is a mapping", "start with `experiment: NAME`");
            return Err(r);
        };
        for (k, _) in map {
            if !KEYS.contains(&k.name.as_str()) {
                let help = match crate::spec::report::closest(&k.name, KEYS.iter().copied()) {
                    Some(c) => format!("did you mean `{c}`? fields: {}", KEYS.join(", ")),
                    None => format!("fields: {}", KEYS.join(", ")),
                };
                r.error(&k.loc, format!("unknown experiment field `{}`", k.name), help);
            }
        }
        let name = match root.get("experiment").and_then(|n| n.as_str()) {
            Some(s) => s.to_string(),
            None => {
                r.error(
                    &root.loc,
                    "an experiment file must name itself with `experiment: NAME`",
                    "add `experiment: my_test`",
                );
                String::new()
            }
        };
        let description = root.get("description").and_then(|n| n.as_str()).unwrap_or("").to_string();
        // model
        let mut circuit = PathBuf::new();
        let mut road = None;
        let mut speed = None;
        let mut settings = Vec::new();
        match root.get("model") {
            None => r.error(&root.loc, "no `model`", "add `model: { circuit: ../networks/ginaf_suspension_box.yaml }`"),
            Some(m) => {
                if let Some(mm) = m.as_map() {
                    for (k, _) in mm {
                        if !["circuit", "vehicle", "road", "speed", "set"].contains(&k.name.as_str()) {
                            r.error(
                                &k.loc,
                                format!("unknown model field `{}`", k.name),
                                "`model` takes `circuit`, or `vehicle` with `road` and `speed`, and `set`",
                            );
                        }
                    }
                }
                match (m.get("circuit").and_then(|n| n.as_str()), m.get("vehicle").and_then(|n| n.as_str())) {
                    (Some(c), None) => circuit = base.join(c),
                    (None, Some(v)) => {
                        circuit = base.join(v);
                        match m.get("road").and_then(|n| n.as_str()) {
                            Some(rd) => road = Some(base.join(rd)),
                            None => r.error(&m.loc, "a vehicle model needs the road it drives over", "add `road: ../roads/ramp.yaml` under `model`"),
                        }
                        if let Some(sp) = m.get("speed") {
                            speed = quantity_dim(sp, Dim::VELOCITY, "`speed`", &mut r);
                        }
                    }
                    (Some(_), Some(_)) => r.error(&m.loc, "`model` names both a circuit and a vehicle", "keep one: `circuit: ...` or `vehicle: ...`"),
                    (None, None) => r.error(&m.loc, "`model` needs `circuit: PATH` or `vehicle: PATH`", "write `model: { circuit: ../networks/ginaf_front_corner.yaml }` or `model: { vehicle: ../vehicles/ginaf_dakar_2008.yaml, road: ../roads/ramp.yaml, speed: 77 km/h }`"),
                }
                if let Some(set) = m.get("set") {
                    match set.as_map() {
                        Some(items) => {
                            for (k, v) in items {
                                match &v.value {
                                    Value::Bool(b) => settings.push(Setting::flag(k.name.clone(), *b)),
                                    _ => {
                                        if let Some(x) = quantity(v, &format!("`{}`", k.name), &mut r) {
                                            settings.push(Setting::num(k.name.clone(), x));
                                        }
                                    }
                                }
                            }
                        }
                        None => r.error(
                            &set.loc,
                            "`set` must be a mapping of `ITEM.FIELD: value`",
                            "write e.g. `set: { manifold.compression.prv4.overshoot: false }`",
                        ),
                    }
                }
            }
        }
        // recordings
        let rec = match root.get("recording") {
            Some(n) => read_recording(&base, n, "recording", &mut r),
            None => {
                r.error(&root.loc, "no `recording`", "add `recording: ../recordings/case.csv`");
                None
            }
        };
        let validation = match (root.get("split"), root.get("validation")) {
            (Some(s), None) => match s.get("validation_from") {
                Some(v) => match &v.value {
                    Value::Number(x) => Some(Validation::From(*x)),
                    Value::String(t) => match parse_as(t, Dim::TIME) {
                        Ok(x) => Some(Validation::From(x)),
                        Err(e) => {
                            r.error(&v.loc, format!("validation_from: {e}"), e.help());
                            None
                        }
                    },
                    _ => {
                        r.error(&v.loc, "validation_from must be a time", "write e.g. `2 s`");
                        None
                    }
                },
                None => {
                    r.error(&s.loc, "`split` needs `validation_from: TIME`", "write `split: { validation_from: 2 s }`");
                    None
                }
            },
            (None, Some(v)) => read_recording(&base, v, "validation", &mut r)
                .map(|(path, recording)| Validation::Recording { path, recording }),
            (Some(s), Some(_)) => {
                r.error(&s.loc, "give either `split` or `validation`, not both", "keep one");
                None
            }
            (None, None) => {
                r.error(
                    &root.loc,
                    "no held-out part: add `split: { validation_from: TIME }` or `validation: RECORDING.csv`",
                    "a diagnosis accepts an effect only if it improves data the fit did not see",
                );
                None
            }
        };
        let mut drive_locs: Vec<(String, Loc)> = Vec::new();
        let drive = root.get("drive").map(|d| match d.as_seq() {
            Some(s) => {
                for n in s {
                    match n.as_str() {
                        Some(x) => drive_locs.push((x.to_string(), n.loc.clone())),
                        None => r.error(
                            &n.loc,
                            "a drive channel must be a channel name",
                            "write e.g. `drive: [FL.cylinder.x, pump.flow]`",
                        ),
                    }
                }
                drive_locs.iter().map(|(x, _)| x.clone()).collect()
            }
            None => {
                r.error(&d.loc, "`drive` must be a list of channel names", "write e.g. `drive: [FL.cylinder.x]`");
                Vec::new()
            }
        });
        // outputs
        let mut outputs = Vec::new();
        match root.get("outputs").and_then(|o| o.as_map()) {
            None => r.error(
                &root.loc,
                "no `outputs` mapping",
                "add `outputs: { FL.accumulator.p: { gain: free, offset: free } }`",
            ),
            Some(items) => {
                for (k, v) in items {
                    let dim = rec.as_ref().and_then(|(_, rc)| rc.channel(&k.name)).map(|c| c.dim);
                    if let Some((p, rc)) = &rec {
                        if dim.is_none() {
                            let help = match crate::spec::report::closest(
                                &k.name,
                                rc.channels.iter().map(|c| c.name.as_str()),
                            ) {
                                Some(c) => format!("did you mean `{c}`?"),
                                None => "name a channel of the recording".into(),
                            };
                            r.error(&k.loc, format!("output `{}` is not a channel of `{}`", k.name, p.display()), help);
                        }
                    }
                    let dim = dim.unwrap_or(Dim::DIMENSIONLESS);
                    let mut o = Output::calibrated(k.name.clone());
                    if let Some(fields) = v.as_map() {
                        for (fk, fv) in fields {
                            match fk.name.as_str() {
                                "gain" => {
                                    if let Some(g) = number_or_free(fv, Dim::DIMENSIONLESS, "gain", &mut r) {
                                        o.gain = g;
                                    }
                                }
                                "offset" => {
                                    if let Some(g) = number_or_free(fv, dim, "offset", &mut r) {
                                        o.offset = g;
                                    }
                                }
                                "noise" => {
                                    if let Some(Some(g)) = number_or_free(fv, dim, "noise", &mut r) {
                                        o.noise = Some(g);
                                    }
                                }
                                "gain_tolerance" => {
                                    if let Some(g) = quantity_dim(fv, Dim::DIMENSIONLESS, "gain_tolerance", &mut r) {
                                        if !(0.0..1.0).contains(&g) {
                                            r.error(&fv.loc, format!("gain_tolerance {g} is outside 0..1"), "write the relative tolerance of the calibrated gain, e.g. `0.02` for 2 %");
                                        }
                                        o.gain_tolerance = g;
                                    }
                                }
                                "offset_tolerance" => {
                                    if let Some(g) = quantity_dim(fv, dim, "offset_tolerance", &mut r) {
                                        if g < 0.0 {
                                            r.error(
                                                &fv.loc,
                                                "offset_tolerance must not be negative",
                                                "write e.g. `0.5 bar`",
                                            );
                                        }
                                        o.offset_tolerance = Some(g.abs());
                                    }
                                }
                                "saturation" => {
                                    let lo = fv
                                        .get("min")
                                        .and_then(|n| quantity_dim(n, dim, "saturation min", &mut r))
                                        .unwrap_or(f64::NEG_INFINITY);
                                    let hi = fv
                                        .get("max")
                                        .and_then(|n| quantity_dim(n, dim, "saturation max", &mut r))
                                        .unwrap_or(f64::INFINITY);
                                    if fv.as_map().is_none() || (fv.get("min").is_none() && fv.get("max").is_none()) {
                                        r.error(
                                            &fv.loc,
                                            "`saturation` needs `min`, `max` or both",
                                            "write e.g. `saturation: { max: 10 V }`",
                                        );
                                    } else if lo >= hi {
                                        r.error(&fv.loc, "saturation min must be below max", "swap them");
                                    }
                                    o.clip = Some((lo, hi));
                                }
                                other => {
                                    const SENSOR: &[&str] = &[
                                        "gain",
                                        "offset",
                                        "noise",
                                        "gain_tolerance",
                                        "offset_tolerance",
                                        "saturation",
                                    ];
                                    let help = match crate::spec::report::closest(other, SENSOR.iter().copied()) {
                                        Some(c) => format!("did you mean `{c}`? sensor fields: {}", SENSOR.join(", ")),
                                        None => format!("sensor fields: {}", SENSOR.join(", ")),
                                    };
                                    r.error(&fk.loc, format!("unknown sensor field `{other}`"), help)
                                }
                            }
                        }
                    } else if !matches!(v.value, Value::Null) {
                        r.error(
                            &v.loc,
                            "a sensor is a mapping `{ gain: ..., offset: ... }`",
                            "write e.g. `{ gain: free, offset: free }`",
                        );
                    }
                    outputs.push(o);
                }
            }
        }
        // parameters
        let mut parameters = Vec::new();
        let mut parameter_locs: Vec<Loc> = Vec::new();
        if let Some(p) = root.get("parameters") {
            match p.as_map() {
                Some(items) => {
                    for (k, v) in items {
                        let (lo, hi) = (v.get("min"), v.get("max"));
                        match (lo, hi) {
                            (Some(a), Some(b)) => {
                                if let (Some(a), Some(b)) = (quantity(a, "min", &mut r), quantity(b, "max", &mut r)) {
                                    if a >= b {
                                        r.error(&v.loc, format!("`{}`: min must be below max", k.name), "swap them");
                                    }
                                    parameters.push(Uncertain { name: k.name.clone(), min: a, max: b });
                                    parameter_locs.push(k.loc.clone());
                                }
                            }
                            _ => r.error(
                                &v.loc,
                                format!("uncertain parameter `{}` needs `min` and `max`", k.name),
                                "write `{ min: 0.5, max: 2 }`",
                            ),
                        }
                    }
                }
                None => r.error(
                    &p.loc,
                    "`parameters` must be a mapping",
                    "write `parameters: { ITEM.FIELD: { min: .., max: .. } }`",
                ),
            }
        }
        let effects: Option<Vec<String>> = root.get("effects").and_then(|e| match &e.value {
            Value::String(s) if s == "all" => None,
            Value::Seq(s) => Some(s.iter().filter_map(|n| n.as_str().map(|x| x.to_string())).collect::<Vec<String>>()),
            _ => {
                r.error(&e.loc, "`effects` must be `all` or a list of catalogue ids", "write `effects: all`");
                None
            }
        });
        if let Some(ids) = &effects {
            for id in ids {
                if super::catalogue::effect(id).is_none() {
                    let loc = root.get("effects").map(|e| e.loc.clone()).unwrap_or(root.loc.clone());
                    r.error(
                        &loc,
                        format!("`{id}` is not in the catalogue"),
                        format!(
                            "catalogue ids: {}",
                            super::catalogue::CATALOGUE.iter().map(|e| e.id).collect::<Vec<_>>().join(", ")
                        ),
                    );
                }
            }
        }
        // against the circuit (a vehicle model names its parameters its own way): every
        // uncertain parameter a numeric field of the circuit with a value, its bounds meeting
        // the field's physical range, every drive channel in the recording and a field that
        // can be driven. A circuit that does not load is reported when the model is loaded.
        if road.is_none() && r.is_empty() {
            if let Ok(model) = super::model::CircuitModel::load(&circuit, settings.clone()) {
                check_against_circuit(
                    &model,
                    &parameters,
                    &parameter_locs,
                    &drive_locs,
                    rec.as_ref().map(|(p, rc)| (p.as_path(), rc)),
                    &mut r,
                );
            }
        }
        if !r.is_empty() {
            return Err(r);
        }
        let (recording_path, recording) = rec.expect("checked above");
        Ok(Experiment {
            name,
            description,
            path: path.to_path_buf(),
            circuit,
            road,
            speed,
            settings,
            recording_path,
            recording,
            drive,
            outputs,
            parameters,
            validation: validation.expect("checked above"),
            effects,
        })
    }
}
