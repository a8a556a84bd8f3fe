//! The model a diagnosis calibrates: parameters by name, SI values in, a simulated
//! [`Recording`] out.
//!
//! **Owns:** the [`Model`] trait (what the engine needs from any model: named parameters,
//! a simulation of one recording's inputs, the components effects attach to, the operating
//! regimes of a simulation, writing the model back as a file) and its first implementation,
//! [`CircuitModel`]: a circuit file driven by recorded cylinder displacements and valve
//! currents (the isolated suspension box of thesis chapter 5).
//! **Must not:** know the catalogue, the fit or the report. The full-vehicle model (issue 5)
//! is a second implementation of [`Model`]; the engine does not change.
//!
//! # Parameter names
//! `ITEM.FIELD`, split at the last dot: `ITEM` is a flattened item name of the circuit
//! (`FL.accumulator`, `FL.manifold.compression.prv4`, `RL.cylinder`, `upper_tank`) and
//! `FIELD` one of its parameters as written in circuit files (`polytropic_exponent`,
//! `overshoot_gain`, `friction_force`, `height`). Values are SI; flags (`overshoot`) are 0 or
//! 1. Every numeric field a kind declares is a parameter: branch kinds through their
//! [`crate::components::KindSpec`], node kinds through [`crate::model::NODE_SPECS`] (one
//! registry: names, units, bounds, defaults), so nothing here lists field names. A compliant
//! node's `compliance:` fields are reached on the node (`NODE.bulk_modulus`, `NODE.oil_volume`
//! for its `volume`); setting one of two alternatives (an accumulator's `oil_volume` or
//! `pressure`) drops the other from the file.
//!
//! # Fits on frozen steps
//! [`CircuitModel`]'s [`Model::simulate_anchored`] simulates each independent part once at
//! the anchor and replays its sub-steps per input interval ([`SimOptions::replay`]) in every
//! simulation of the fit, so that the cost is smooth in the parameters (issue 13); in a fit
//! of bulk moduli alone ([`Model::simulate_fit`]) a part with compliant nodes runs RK4 at its
//! stable step (the whole of RK4's stability limit, `FIT_STABILITY_SHARE`), not ROS2
//! (`run_part`; `tests/diagnose_compliance_smooth.rs`). The sequences are kept in [`StepSequences`], which
//! the vehicle's model shares.
//!
//! # Profiling
//! With the environment variable `HYDRONET_SIM_LOG` set, every circuit simulation writes one
//! `SIMLOG` line to stderr: method, whether it replays a sequence, network solves, steps,
//! rejected steps, seconds; with `HYDRONET_SIM_LOG=bt` also the diagnosis functions that
//! asked for it (from a backtrace: slow, for counting per phase; BENCHMARKS.md, session 9).
//!
//! # Outputs of the circuit model
//! Every channel `hydronet simulate` writes, except that `CYL.F` is the *total* cylinder
//! force (hydraulic plus the additional forces of section 3.3.2: a load cell measures both).

use crate::model::{self as cm, Circuit, NodeKind};
use crate::recording::Recording;
use crate::sim::{self, SimOptions};
use crate::spec::circuit::{self as raw, RawCircuit};
use crate::spec::tree::{self, Key, Loc, Node, Value};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// One parameter setting: `ITEM.FIELD = value` (SI; flags 0/1).
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub name: String,
    pub value: f64,
    /// A flag rather than a number (`overshoot: true`).
    pub flag: bool,
}

impl Setting {
    /// A numeric setting.
    pub fn num(name: impl Into<String>, value: f64) -> Self {
        Setting { name: name.into(), value, flag: false }
    }
    /// A flag setting.
    pub fn flag(name: impl Into<String>, on: bool) -> Self {
        Setting { name: name.into(), value: if on { 1.0 } else { 0.0 }, flag: true }
    }
}

/// A part of the model an effect can attach to.
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// Item name (`FL.accumulator`).
    pub name: String,
    /// What it is: `accumulator`, `cylinder`, a branch kind (`check_valve`, `relief_valve`,
    /// `elbow`, `fitting`, `hose`, ...); a vehicle model adds `tyre`, `chassis`, ...
    pub kind: String,
}

/// Operating regime of a simulation: a named set of samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Regime {
    /// Regime family (`end_of_stroke`, `velocity_reversal`, `high_flow`, `relief_open`,
    /// `check_open`, `fast_pressure_change`; vehicle models add `tyre_off_ground`, ...).
    pub kind: String,
    /// The component it is about (`FL.cylinder`, `FL.manifold.compression`).
    pub component: String,
    /// One flag per sample of the simulation.
    pub mask: Vec<bool>,
}

/// A nonparametric correction of a model: a table of values at fixed knots of one of its
/// local states, fitted as ordinary parameters (the discrepancy of a grey-box model), so that
/// a report can say what the physics it lacks looks like.
#[derive(Clone, Debug)]
pub struct Discrepancy {
    /// The component it acts on (`strut`).
    pub component: String,
    /// In words: what is added where (`a force of the compression rate at strut`).
    pub description: String,
    /// Settings that place the table (its knot scale).
    pub fixed: Vec<Setting>,
    /// The table's values, fitted (start 0: no correction).
    pub params: Vec<super::calibrate::FitParam>,
    /// The knots of the table, SI, one per parameter.
    pub knots: Vec<f64>,
    /// The knot scale, SI (for [`super::shape::describe`]).
    pub scale: f64,
}

/// A local state of a simulation (a cylinder's compression rate, its acceleration, its
/// compression) in which the stand-in test ([`super::select::local_correction`]) writes a
/// model-free correction of every compared channel.
#[derive(Clone, Debug)]
pub struct LocalState {
    /// The component it belongs to (`strut`).
    pub component: String,
    /// What it is, for the report's words (`acceleration`).
    pub quantity: String,
    /// Its SI unit (`m/s^2`).
    pub unit: String,
    /// One value per sample of the simulation.
    pub values: Vec<f64>,
    /// `Some(scale)`: the correction is a table over `scale * VELOCITY_KNOTS` (piecewise
    /// linear in the state, one value per knot); `None`: a term proportional to the state.
    pub table_scale: Option<f64>,
}

/// The local states of cylinder `c` in simulation `sim` (channels `c.x`, `c.v`, SI): its
/// compression rate (a table over its largest), its acceleration (central differences of the
/// rate, one-sided at the ends) and its compression; none without both channels.
pub fn cylinder_local_states(c: &str, sim: &Recording) -> Vec<LocalState> {
    let (Some(x), Some(v)) = (sim.channel(&format!("{c}.x")), sim.channel(&format!("{c}.v"))) else {
        return Vec::new();
    };
    let vmax = v.values.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let (t, vv) = (&sim.time, &v.values);
    let n = t.len().min(vv.len());
    if !(vmax > 0.0) || n < 3 {
        return Vec::new();
    }
    let a: Vec<f64> = (0..n)
        .map(|i| {
            let (i0, i1) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = t[i1] - t[i0];
            if dt > 0.0 {
                (vv[i1] - vv[i0]) / dt
            } else {
                0.0
            }
        })
        .collect();
    let state = |q: &str, u: &str, values: Vec<f64>, table_scale| LocalState {
        component: c.to_string(),
        quantity: q.into(),
        unit: u.into(),
        values,
        table_scale,
    };
    vec![
        state("compression rate", "m/s", vv.clone(), Some(vmax)),
        state("acceleration", "m/s^2", a, None),
        state("compression", "m", x.values.clone(), None),
    ]
}

/// What the diagnosis engine needs from a model.
pub trait Model: Send + Sync {
    /// Name for reports.
    fn name(&self) -> &str;
    /// Current value (SI, flags 0/1) of a parameter, with the baseline settings applied.
    fn parameter(&self, name: &str) -> Result<f64, String>;
    /// Simulate the inputs of `rec` (drive channels only are read) with `settings` on top of
    /// the baseline; the result has `rec`'s time base.
    fn simulate(&self, settings: &[Setting], rec: &Recording) -> Result<Recording, String>;
    /// Simulate as [`Model::simulate`], on the time steps the model takes at `anchor` (a
    /// fit's start): a model whose integrator chooses its steps from the solution gives
    /// results that jump with the parameters at the scale of a fit's finite differences;
    /// on one frozen step sequence they are smooth (issue 22). Default: [`Model::simulate`]
    /// (a model whose steps do not depend on its parameters).
    fn simulate_anchored(
        &self,
        settings: &[Setting],
        anchor: &[Setting],
        rec: &Recording,
    ) -> Result<Recording, String> {
        let _ = anchor;
        self.simulate(settings, rec)
    }
    /// The channels the engine compares, told once before a diagnosis: a model may record
    /// only these in [`Model::simulate_anchored`], which the fits alone call and read only
    /// for their residual (the vehicle then skips the struts' evaluation at each sample).
    /// Default: ignored.
    fn compare_channels(&self, names: &[String]) {
        let _ = names;
    }

    /// [`Model::simulate_anchored`] inside a fit that moves the parameters `free` (names): a
    /// model may choose its integrator by what the fit moves (a circuit whose fit moves a
    /// bulk modulus runs its compliant parts with RK4 at their stable step). Default:
    /// [`Model::simulate_anchored`].
    fn simulate_fit(
        &self,
        settings: &[Setting],
        anchor: &[Setting],
        free: &[String],
        rec: &Recording,
    ) -> Result<Recording, String> {
        let _ = free;
        self.simulate_anchored(settings, anchor, rec)
    }
    /// Forward-difference step of the fits, relative to `1 + |x|` with `x` a parameter in
    /// units of its scale (default [`super::calibrate::FD_STEP`]): above the simulation's
    /// numerical noise, below the scale the cost bends on.
    fn fd_step(&self) -> f64 {
        super::calibrate::FD_STEP
    }
    /// Start values besides the catalogue's for parameter `name` of an effect, from the
    /// model and the measured data (a fuel spring from the fuel mass and the frequencies in
    /// the recording); each gives the effect another candidate (multi-start). Default: none.
    fn starts(&self, name: &str, data: &super::calibrate::Data) -> Vec<f64> {
        let _ = (name, data);
        Vec::new()
    }
    /// Components effects may attach to.
    fn components(&self) -> Vec<Component>;
    /// Operating regimes of a simulation made by [`Model::simulate`].
    fn regimes(&self, sim: &Recording) -> Vec<Regime>;
    /// The physical range of a parameter as the model declares it (`None`: unbounded or
    /// unknown); a fit keeps within it, whatever bounds an experiment gives.
    fn bounds(&self, name: &str) -> Option<(f64, f64)> {
        let _ = name;
        None
    }
    /// Whether parameter `name` exists but the model does not use it now, so that giving it
    /// a value switches an effect on (an incompressible node's `bulk_modulus`: its value is
    /// where `oil_compliance` starts, not the model's state). Default: every parameter is
    /// in use.
    fn switches_on(&self, name: &str) -> bool {
        let _ = name;
        false
    }
    /// Names of the recording channels that drive the model (present in `rec`).
    fn drive_channels(&self, rec: &Recording) -> Vec<String>;
    /// Nonparametric corrections the engine may fit when no named effect brings a channel to
    /// its noise floor (a smooth force of a cylinder's velocity, ...), scaled to simulation
    /// `sim` of the current model (default: none).
    fn discrepancies(&self, sim: &Recording) -> Vec<Discrepancy> {
        let _ = sim;
        Vec::new()
    }
    /// The local states of simulation `sim` a model-free correction may be written in
    /// ([`LocalState`]; the stand-in test of docs/diagnose.md). Default: none (the test is
    /// then not made).
    fn local_states(&self, sim: &Recording) -> Vec<LocalState> {
        let _ = sim;
        Vec::new()
    }
    /// Write the model with `settings` (baseline settings included) as a file its own
    /// simulate command runs.
    fn write(&self, settings: &[Setting], path: &Path) -> Result<(), String>;
}

/// Settings (and a model's extra inputs, such as a speed) as bits: the key of a simulation.
pub type SettingsKey = Vec<(String, u64)>;

/// The cache key of a simulation with key `key` made on the step sequence of the anchor with
/// key `anchor` (if any): the same settings on other steps are another result.
pub fn anchored_key(key: &[(String, u64)], anchor: Option<&[(String, u64)]>) -> SettingsKey {
    let mut k = key.to_vec();
    if let Some(a) = anchor {
        k.push(("<anchor>".into(), 0));
        k.extend(a.iter().cloned());
    }
    k
}

/// The step sequences of anchor runs ([`Model::simulate_anchored`]), by key: each computed
/// once (threads asking for the same one wait for it), a pure function of its anchor, so that
/// the fits built on it do not depend on which thread or which earlier run asked first. The
/// vehicle keeps its adaptive step ends here ([`crate::vehicle::run::RunOptions::replay`]),
/// a circuit the sub-steps of each input interval of its ROS2 parts
/// ([`crate::sim::SimOptions::replay`]). Cleared when it holds [`SEQUENCES`].
pub struct StepSequences<K, S> {
    cells: std::sync::Mutex<Vec<(K, Arc<std::sync::OnceLock<Result<S, String>>>)>>,
}

/// Most step sequences a [`StepSequences`] keeps.
pub const SEQUENCES: usize = 256;

impl<K, S> Default for StepSequences<K, S> {
    fn default() -> Self {
        StepSequences { cells: std::sync::Mutex::new(Vec::new()) }
    }
}

impl<K: PartialEq, S: Clone> StepSequences<K, S> {
    /// The sequence of `key`, from `run` (the anchor's error-controlled run) the first time.
    pub fn get(&self, key: K, run: impl FnOnce() -> Result<S, String>) -> Result<S, String> {
        let cell = {
            let mut c = self.cells.lock().map_err(|_| "the step-sequence cache is poisoned".to_string())?;
            match c.iter().find(|(k, _)| *k == key) {
                Some((_, cell)) => cell.clone(),
                None => {
                    if c.len() >= SEQUENCES {
                        c.clear();
                    }
                    let cell = Arc::new(std::sync::OnceLock::new());
                    c.push((key, cell.clone()));
                    cell
                }
            }
        };
        cell.get_or_init(run).clone()
    }

    /// Keep `value` as the sequence of `key` unless one is there already (an error-controlled
    /// run's own steps, the sequence a fit anchored at its settings would compute).
    pub fn put(&self, key: K, value: S) {
        if let Ok(mut c) = self.cells.lock() {
            if c.iter().any(|(k, _)| *k == key) {
                return;
            }
            if c.len() >= SEQUENCES {
                c.clear();
            }
            let cell = Arc::new(std::sync::OnceLock::new());
            let _ = cell.set(Ok(value));
            c.push((key, cell));
        }
    }
}

/// A circuit part's key: the part, the settings that reach it, the recording's fingerprint.
type PartKey = (usize, SettingsKey, u64);

/// A circuit file as a [`Model`]: flattened once, rebuilt with the settings for each run.
pub struct CircuitModel {
    path: PathBuf,
    raw: RawCircuit,
    /// The independent parts of the circuit (no branch or cylinder joins two of them),
    /// simulated separately: the same equations, a smaller network per solve and each
    /// part's own stable step (the box: FL, FR and the cross-linked rear).
    parts: Vec<RawCircuit>,
    /// Part simulations already made, keyed by part, the settings that reach it and the
    /// recording (a candidate on FR leaves FL and the rear as they were: those come from
    /// here). Cleared when it holds [`CACHE_ENTRIES`].
    cache: std::sync::Mutex<std::collections::HashMap<PartKey, Recording>>,
    /// The ROS2 step sequences of parts at anchors ([`Model::simulate_anchored`]); `None`
    /// for a part its anchor runs with an explicit method (its steps do not move with the
    /// parameters but at its stable-step estimate).
    steps: StepSequences<PartKey, Option<Arc<sim::StepSequence>>>,
    /// Settings the experiment applies to the file (`overshoot: false`, ...).
    pub baseline: Vec<Setting>,
    info: Info,
    pub options: SimOptions,
}

/// Most part simulations kept by a [`CircuitModel`].
pub const CACHE_ENTRIES: usize = 256;

/// A fingerprint of a recording's drive (time base and values).
fn fingerprint(rec: &Recording) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    rec.time.len().hash(&mut h);
    for t in &rec.time {
        t.to_bits().hash(&mut h);
    }
    for c in &rec.channels {
        c.name.hash(&mut h);
        for v in &c.values {
            v.to_bits().hash(&mut h);
        }
    }
    h.finish()
}

/// What the regimes need, copied out of the circuit (a `Circuit` is rebuilt per run).
struct Info {
    name: String,
    cylinders: Vec<(String, f64, f64)>,
    /// (branch name, kind, group name)
    branches: Vec<(String, String, Option<String>)>,
    groups: Vec<String>,
    chambers: Vec<String>,
    accumulators: Vec<String>,
    tanks: Vec<String>,
    /// Junctions and chambers with an oil volume (compliant, or `oil_volume` given): (name,
    /// kind, the `oil_volume` of an incompressible one).
    oil_nodes: Vec<(String, &'static str, Option<f64>)>,
    /// The fluid's bulk modulus, Pa: where `oil_compliance` switches a node on.
    bulk_modulus: f64,
}

fn bad(e: crate::spec::report::Report) -> String {
    e.to_string()
}

/// Put `field = value` into a node's fields: a compliant node's block field into its
/// `compliance:` block, and an alternative (`oil_volume` for `pressure`) replacing the other.
fn put_node_field(fields: &mut Vec<(Key, Node)>, kind: &str, field: &str, value: Node) {
    let alias = cm::COMPLIANCE_ALIASES.iter().find(|(f, _)| *f == field).map(|(_, inner)| *inner);
    if let (Some(inner), Some(block)) =
        (alias, fields.iter_mut().find(|(k, _)| k.name == "compliance").and_then(|(_, v)| map_mut(v)))
    {
        put(block, inner, value);
        return;
    }
    if let Some(spec) = cm::node_kind_spec(kind) {
        for &(a, b) in spec.alternatives {
            let other = if field == a {
                b
            } else if field == b {
                a
            } else {
                continue;
            };
            fields.retain(|(k, _)| k.name != other);
        }
    }
    put(fields, field, value);
}

/// Put `FIELD = value` into a flattened item's fields (replacing what is there).
fn apply(raw: &mut RawCircuit, s: &Setting) -> Result<(), String> {
    let (item, field) =
        s.name.rsplit_once('.').ok_or_else(|| format!("parameter `{}` must be `ITEM.FIELD`", s.name))?;
    let file: Arc<str> = Arc::from("<diagnose setting>");
    let loc = Loc::new(&file, 1, 1);
    let value = if s.flag { Value::Bool(s.value != 0.0) } else { Value::Number(s.value) };
    if let Some(n) = raw.nodes.iter_mut().find(|n| n.name == item) {
        put_node_field(&mut n.fields, &n.kind, field, Node { value, loc });
        return Ok(());
    }
    let entry = (Key { name: field.to_string(), loc: loc.clone() }, Node { value, loc });
    let fields = if let Some(b) = raw.branches.iter_mut().find(|b| b.name == item) {
        &mut b.fields
    } else if let Some(c) = raw.cylinders.iter_mut().find(|c| c.name == item) {
        &mut c.fields
    } else {
        return Err(format!("parameter `{}`: `{item}` is not a branch, node or cylinder of the circuit", s.name));
    };
    fields.retain(|(k, _)| k.name != field);
    fields.push(entry);
    Ok(())
}

impl CircuitModel {
    /// Load a circuit file; `baseline` settings are checked by building the circuit once.
    pub fn load(path: &Path, baseline: Vec<Setting>) -> Result<Self, String> {
        let (raw, report) = raw::load_circuit(path);
        if !report.is_empty() {
            return Err(bad(report));
        }
        let parts = split(&raw);
        let mut m = CircuitModel {
            path: path.to_path_buf(),
            raw,
            parts,
            cache: Default::default(),
            steps: Default::default(),
            baseline,
            info: Info {
                name: String::new(),
                cylinders: vec![],
                branches: vec![],
                groups: vec![],
                chambers: vec![],
                accumulators: vec![],
                tanks: vec![],
                oil_nodes: vec![],
                bulk_modulus: 0.0,
            },
            options: SimOptions::default(),
        };
        let c = m.build(&[])?;
        // the `oil_volume` of an incompressible junction or chamber (the circuit does not keep
        // it): read from the flattened file with the baseline applied
        let mut raw_now = m.raw.clone();
        for s in &m.baseline {
            apply(&mut raw_now, s)?;
        }
        let oil_nodes = c
            .nodes
            .iter()
            .filter(|n| matches!(n.kind, NodeKind::Junction | NodeKind::Chamber))
            .filter_map(|n| {
                if n.compliance.is_some() {
                    return Some((n.name.clone(), n.kind.name(), None));
                }
                let rn = raw_now.nodes.iter().find(|r| r.name == n.name)?;
                let (_, v) = rn.fields.iter().find(|(k, _)| k.name == "oil_volume")?;
                let mut r = crate::spec::report::Report::new();
                let v = cm::params::read_quantity(v, crate::units::Dim::VOLUME, "oil_volume", &mut r)?;
                Some((n.name.clone(), n.kind.name(), Some(v)))
            })
            .collect();
        m.info = Info {
            tanks: c.nodes.iter().filter(|n| matches!(n.kind, NodeKind::Tank(_))).map(|n| n.name.clone()).collect(),
            oil_nodes,
            bulk_modulus: c.fluid.bulk_modulus,
            name: c.name.clone(),
            cylinders: c.cylinders.iter().map(|cy| (cy.name.clone(), cy.stroke, cy.extra.static_rate)).collect(),
            branches: c
                .branches
                .iter()
                .map(|b| (b.name.clone(), b.kind.to_string(), b.group.map(|g| c.groups[g].name.clone())))
                .collect(),
            groups: c.groups.iter().map(|g| g.name.clone()).collect(),
            chambers: c.nodes.iter().filter(|n| matches!(n.kind, NodeKind::Chamber)).map(|n| n.name.clone()).collect(),
            accumulators: c
                .nodes
                .iter()
                .filter(|n| matches!(n.kind, NodeKind::Accumulator(_)))
                .map(|n| n.name.clone())
                .collect(),
        };
        Ok(m)
    }

    /// The validated circuit with the baseline and `settings` applied.
    pub fn build(&self, settings: &[Setting]) -> Result<Circuit, String> {
        let mut raw = self.raw.clone();
        for s in self.baseline.iter().chain(settings) {
            apply(&mut raw, s)?;
        }
        let mut r = crate::spec::report::Report::new();
        let c = cm::build(&raw, &mut r);
        match c {
            Some(c) if r.is_empty() => Ok(c),
            _ => Err(format!(
                "the circuit with settings {}: {}",
                settings.iter().map(|s| format!("{}={}", s.name, s.value)).collect::<Vec<_>>().join(", "),
                bad(r)
            )),
        }
    }

    /// The circuit file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Part `pi` with the baseline and `settings` applied: the raw part, the key of the
    /// settings that reach it, and which of them did.
    fn part(&self, pi: usize, settings: &[Setting]) -> (RawCircuit, SettingsKey, Vec<bool>) {
        let mut raw = self.parts[pi].clone();
        let mut key = Vec::new();
        let mut placed = Vec::new();
        for s in self.baseline.iter().chain(settings) {
            let ok = apply(&mut raw, s).is_ok();
            if ok {
                key.push((s.name.clone(), s.value.to_bits()));
            }
            placed.push(ok);
        }
        (raw, key, placed)
    }

    /// Simulate a built part over `rec`, with its steps chosen or on the step sequence
    /// `replay`; also its step sequence where it can be replayed. `fit`: a simulation inside
    /// a fit of a bulk modulus ([`Model::simulate_fit`]), where a part with compliant nodes
    /// (and no tank or force-driven cylinder, which need ROS2) runs RK4 at its stable step
    /// rather than ROS2: at `pressure_tol` ROS2 is neither accurate enough for 40 dB data nor smooth in
    /// the bulk modulus, even on frozen steps (docs/diagnose.md, "Compliant circuits and the
    /// smoothness of a fit").
    fn run_part(
        &self,
        raw: &RawCircuit,
        settings: &[Setting],
        rec: &Recording,
        replay: Option<Arc<sim::StepSequence>>,
        fit: bool,
    ) -> Result<(Recording, Option<Arc<sim::StepSequence>>), String> {
        let mut r = crate::spec::report::Report::new();
        let c = match cm::build(raw, &mut r) {
            Some(c) if r.is_empty() => c,
            _ => {
                return Err(format!(
                    "the circuit with settings {}: {}",
                    settings.iter().map(|s| format!("{}={}", s.name, s.value)).collect::<Vec<_>>().join(", "),
                    bad(r)
                ))
            }
        };
        // (not with a thermal accumulator either: with the gas temperature as a state the
        // stable step estimated at the start does not hold along the run, and the explicit
        // run redoes its intervals with up to 64 times the sub-steps: over a minute a run on
        // the heat cases' strut compliant at 1.4 GPa, ROS2 0.27 s)
        let thermal = c.nodes.iter().any(|n| matches!(&n.kind, NodeKind::Accumulator(a) if a.is_thermal()));
        let explicit = fit
            && !thermal
            && c.nodes.iter().any(|n| n.compliance.is_some())
            && !c.nodes.iter().any(|n| matches!(n.kind, NodeKind::Tank(_)))
            && c.cylinders.iter().all(|cy| cy.load.is_none());
        let mut options = SimOptions { replay, ..self.options.clone() };
        if explicit {
            options.method = sim::Method::Rk4;
            options.auto_implicit = false;
            // but not where RK4's stable step is far below the input interval (a small rod
            // chamber made compliant: 100 sub-steps, 1.2 million solves a run against ROS2's
            // 81000): ROS2 there, its steps replayed as any other ROS2 part's
            options.max_explicit_substeps = Some(FIT_EXPLICIT_SUBSTEPS);
            // at the whole of RK4's stability limit: the sub-steps are frozen at the anchor,
            // and the start (every flow at zero, the orifices in their laminar core) is the
            // stiffest point of these runs
            options.stability_share = FIT_STABILITY_SHARE;
        }
        let (out, method, intervals) = simulate_circuit(&c, rec, &options)?;
        // a part with a tank is not replayed: its spill switches on where the level reaches
        // the rim, and an anchor's steps, placed for the anchor's rim, do not resolve another
        // rim's onset (on frozen steps the cascaded tanks' rim and share fitted on the two
        // halves disagreed, share 0.44 against 0.60, and the split-half check took the
        // overflow out); its fits run error-controlled as before
        let replayable =
            (explicit || method == sim::Method::Ros2) && !c.nodes.iter().any(|n| matches!(n.kind, NodeKind::Tank(_)));
        Ok((out, replayable.then(|| Arc::new(intervals))))
    }

    fn cached(&self, key: &PartKey) -> Option<Recording> {
        self.cache.lock().ok().and_then(|c| c.get(key).cloned())
    }

    fn store(&self, key: PartKey, sim: &Recording) {
        if let Ok(mut cache) = self.cache.lock() {
            if cache.len() >= CACHE_ENTRIES {
                cache.clear();
            }
            cache.insert(key, sim.clone());
        }
    }

    /// [`Model::simulate`], or with `anchor` [`Model::simulate_anchored`]: each part that its
    /// anchor runs with ROS2 replays the anchor's error-controlled steps (no step-error check,
    /// no redo: smooth in the parameters); where the replay fails (a parameter far from the
    /// anchor's), error-controlled steps.
    fn simulate_parts(
        &self,
        settings: &[Setting],
        anchor: Option<&[Setting]>,
        explicit: bool,
        rec: &Recording,
    ) -> Result<Recording, String> {
        let n_all = self.baseline.len() + settings.len();
        let mut placed = vec![false; n_all];
        let mut out = Recording { time: rec.time.clone(), channels: Vec::new() };
        let fp = fingerprint(rec);
        for pi in 0..self.parts.len() {
            let (raw, key, here) = self.part(pi, settings);
            for (p, h) in placed.iter_mut().zip(&here) {
                *p |= *h;
            }
            // the anchor's step sequence for this part (its run is kept: as the anchor's
            // simulation on its own steps, or where it has none to replay, the plain one)
            let sequence = match anchor {
                Some(a) => {
                    let (araw, akey0, _) = self.part(pi, a);
                    let plain = (pi, akey0.clone(), fp);
                    // the RK4 sequences apart from the ROS2 ones
                    let akey = if explicit { anchored_key(&akey0, Some(&[("<rk4>".to_string(), 1)])) } else { akey0 };
                    self.steps
                        .get((pi, akey.clone(), fp), || {
                            let (sim, seq) = self.run_part(&araw, a, rec, None, explicit)?;
                            let own = if seq.is_some() {
                                (pi, anchored_key(&plain.1, Some(&akey)), fp)
                            } else {
                                plain.clone()
                            };
                            self.store(own, &sim);
                            Ok(seq)
                        })
                        .ok()
                        .flatten()
                        .map(|seq| (seq, akey))
                }
                None => None,
            };
            let ckey = (pi, anchored_key(&key, sequence.as_ref().map(|(_, a)| a.as_slice())), fp);
            if let Some(hit) = self.cached(&ckey) {
                out.channels.extend(hit.channels);
                continue;
            }
            // where the replay fails (a parameter far from the anchor's, an explicit step
            // beyond its stability), the fit's method on the part's own steps
            let sim = match sequence {
                Some((seq, _)) => match self.run_part(&raw, settings, rec, Some(seq), explicit) {
                    Ok((sim, _)) => sim,
                    Err(_) => self.run_part(&raw, settings, rec, None, explicit)?.0,
                },
                None => self.run_part(&raw, settings, rec, None, false)?.0,
            };
            self.store(ckey, &sim);
            out.channels.extend(sim.channels);
        }
        if let Some(k) = placed.iter().position(|p| !p) {
            let name = self.baseline.iter().chain(settings).nth(k).map(|s| s.name.clone()).unwrap_or_default();
            return Err(format!("parameter `{name}`: no branch, node or cylinder of the circuit has that name"));
        }
        Ok(out)
    }
}

/// Simulate one validated circuit over a recording's drive; `CYL.F` made the total force.
/// Also the method the run used and its step sequence ([`SimOptions::replay`]).
fn simulate_circuit(
    c: &Circuit,
    rec: &Recording,
    options: &SimOptions,
) -> Result<(Recording, sim::Method, sim::StepSequence), String> {
    let (drive, _) = sim::drive_from_recording(c, rec)?;
    // compliant nodes run ROS2 here but inside fits (`CircuitModel::run_part`). ROS2 retries
    // a step where its error estimate passes `pressure_tol`, a discrete decision that
    // makes the output jump as a bulk modulus moves (on the independent 0.6 GPa strut the
    // fit stalled at 1.46 GPa): inside a fit the steps of its anchor are replayed instead
    // (`simulate_anchored`)
    let t0 = std::time::Instant::now();
    let res = sim::simulate(c, &drive, &rec.time, options.clone(), None).map_err(|e| e.to_string())?;
    if sim_log() {
        // with `HYDRONET_SIM_LOG=bt` also the chain of diagnosis functions that asked for it
        let chain = if std::env::var("HYDRONET_SIM_LOG").map(|v| v == "bt").unwrap_or(false) {
            let bt = std::backtrace::Backtrace::force_capture().to_string();
            let mut names: Vec<String> = Vec::new();
            for line in bt.lines() {
                let l = line.trim();
                if let Some(pos) = l.find("hydronet::diagnose::") {
                    let n = l[pos + 20..].replace("::{{closure}}", "");
                    if names.last() != Some(&n) {
                        names.push(n);
                    }
                }
            }
            names.reverse();
            names.join(">")
        } else {
            String::new()
        };
        eprintln!(
            "SIMLOG {:?} replay={} solves={} steps={} rejected={} secs={:.4} {}",
            res.method,
            options.replay.is_some(),
            res.solves,
            res.steps,
            res.rejected,
            t0.elapsed().as_secs_f64(),
            chain
        );
    }
    let mut out = res.recording;
    for cy in &c.cylinders {
        let extra_name = format!("{}.F_extra", cy.name);
        if let Some(k) = out.channels.iter().position(|ch| ch.name == extra_name) {
            let extra = out.channels[k].values.clone();
            if let Some(f) = out.channels.iter_mut().find(|ch| ch.name == format!("{}.F", cy.name)) {
                for (v, e) in f.values.iter_mut().zip(&extra) {
                    *v += e;
                }
            }
        }
    }
    Ok((out, res.method, res.intervals))
}

/// Whether each circuit simulation writes one `SIMLOG` line to stderr (method, replay,
/// solves, steps, seconds): the environment variable `HYDRONET_SIM_LOG` set, for profiling
/// a diagnosis (BENCHMARKS.md, session 9).
fn sim_log() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| std::env::var_os("HYDRONET_SIM_LOG").is_some())
}

/// The share of RK4's stability limit a fit of bulk moduli keeps its sub-steps within
/// ([`SimOptions::stability_share`]; plain runs 0.5): half the sub-steps of session 8 (the
/// 0.6 GPa strut's fits from 1.5 GPa 10 instead of 20 per 2 ms sample), the fitted modulus
/// within 0.05 % and the cost as smooth (`tests/diagnose_compliance_smooth.rs`; BENCHMARKS.md,
/// "Session 9: compliant strut diagnoses").
const FIT_STABILITY_SHARE: f64 = 1.0;

/// Most RK4 sub-steps per input interval in a fit of bulk moduli (`CircuitModel::run_part`):
/// the independent strut's 0.6 L piston chamber takes 10 at 0.6-1.5 GPa, its 0.3 L rod
/// chamber about 100.
const FIT_EXPLICIT_SUBSTEPS: usize = 32;

/// The independent parts of a flat circuit: nodes joined by a branch or a cylinder belong to
/// one part. One part gives the circuit back unchanged.
pub fn split(raw: &RawCircuit) -> Vec<RawCircuit> {
    let index: std::collections::HashMap<&str, usize> =
        raw.nodes.iter().enumerate().map(|(i, n)| (n.name.as_str(), i)).collect();
    let mut uf = petgraph::unionfind::UnionFind::<usize>::new(raw.nodes.len());
    let mut join = |a: &str, b: &str| {
        if let (Some(&x), Some(&y)) = (index.get(a), index.get(b)) {
            uf.union(x, y);
        }
    };
    for b in &raw.branches {
        join(&b.from.0, &b.to.0);
    }
    for c in &raw.cylinders {
        join(&c.piston.0, &c.rod.0);
    }
    // a tank's spill joins it to the tank it falls into
    for n in &raw.nodes {
        if let Some(to) = n.fields.iter().find(|(k, _)| k.name == "overflow_to").and_then(|(_, v)| v.as_str()) {
            join(&n.name, to);
        }
    }
    let labels = uf.into_labeling();
    let mut roots: Vec<usize> = labels.clone();
    roots.sort_unstable();
    roots.dedup();
    if roots.len() <= 1 {
        return vec![raw.clone()];
    }
    let part_of = |name: &str| index.get(name).map(|&i| labels[i]);
    roots
        .iter()
        .map(|&root| {
            let mut p = RawCircuit {
                name: raw.name.clone(),
                description: raw.description.clone(),
                file: raw.file.clone(),
                fluid: raw.fluid.clone(),
                ..Default::default()
            };
            p.nodes = raw.nodes.iter().filter(|n| part_of(&n.name) == Some(root)).cloned().collect();
            p.cylinders = raw.cylinders.iter().filter(|c| part_of(&c.piston.0) == Some(root)).cloned().collect();
            let mut gmap: std::collections::HashMap<usize, usize> = std::collections::HashMap::new();
            for b in raw.branches.iter().filter(|b| part_of(&b.from.0) == Some(root)) {
                let mut b = b.clone();
                if let Some(g) = b.group {
                    let next = gmap.len();
                    let ng = *gmap.entry(g).or_insert(next);
                    if ng == p.groups.len() {
                        p.groups.push(raw.groups[g].clone());
                    }
                    b.group = Some(ng);
                }
                p.branches.push(b);
            }
            p
        })
        .collect()
}

/// A parameter's value in a built circuit.
pub fn circuit_parameter(c: &Circuit, name: &str) -> Result<f64, String> {
    let (item, field) = name.rsplit_once('.').ok_or_else(|| format!("parameter `{name}` must be `ITEM.FIELD`"))?;
    if let Some(b) = c.branch(item) {
        return match c.branches[b].params.get(field) {
            Some(crate::components::ParamValue::Number(v)) => Ok(*v),
            Some(crate::components::ParamValue::Bool(v)) => Ok(if *v { 1.0 } else { 0.0 }),
            Some(_) => Err(format!("`{name}` is a table, not a number")),
            None => Err(format!("branch `{item}` ({}) has no parameter `{field}`", c.branches[b].kind)),
        };
    }
    if let Some(n) = c.node(item) {
        return match cm::node_field(c, n, field)? {
            Some(v) => Ok(v),
            None => Err(format!("node `{item}` ({}) has no value for `{field}` in the circuit file (it is optional and absent); give it a value there first", c.nodes[n].kind.name())),
        };
    }
    if let Some(i) = c.cylinder(item) {
        // every field of CYLINDER_PARAMS (model::Circuit::cylinder_parameter)
        return c.cylinder_parameter(i, field).ok_or_else(|| format!("cylinder `{item}` has no parameter `{field}`"));
    }
    Err(format!("`{item}` is not a branch, node or cylinder of `{}`", c.name))
}

/// The physical range of a circuit parameter `ITEM.FIELD` as its kind declares it (a hose's
/// `friction_scale` 0.7-5): a value outside does not build.
pub fn circuit_bounds(c: &Circuit, name: &str) -> Option<(f64, f64)> {
    let (item, field) = name.rsplit_once('.')?;
    let specs: &[crate::components::ParamSpec] = if let Some(b) = c.branch(item) {
        crate::components::kind(c.branches[b].kind)?.params
    } else if let Some(n) = c.node(item) {
        return cm::node_field_spec(&c.nodes[n], field).map(|(s, _)| s.bounds);
    } else if c.cylinder(item).is_some() {
        cm::CYLINDER_PARAMS
    } else {
        return None;
    };
    specs.iter().find(|s| s.name == field).map(|s| s.bounds)
}

impl Model for CircuitModel {
    fn name(&self) -> &str {
        &self.info.name
    }

    fn bounds(&self, name: &str) -> Option<(f64, f64)> {
        circuit_bounds(&self.build(&[]).ok()?, name)
    }

    fn parameter(&self, name: &str) -> Result<f64, String> {
        let c = self.build(&[])?;
        let value = circuit_parameter(&c, name);
        // an incompressible node with an oil volume: `bulk_modulus` is where `oil_compliance`
        // switches it on (the fluid's), `oil_volume` the file's
        if value.is_err() {
            if let Some((item, field)) = name.rsplit_once('.') {
                if let Some((_, _, Some(v))) = self.info.oil_nodes.iter().find(|(n, _, _)| n == item) {
                    match field {
                        "oil_volume" => return Ok(*v),
                        "bulk_modulus" => return Ok(self.info.bulk_modulus),
                        _ => {}
                    }
                }
            }
        }
        value
    }

    fn switches_on(&self, name: &str) -> bool {
        // an incompressible node with an oil volume: its `bulk_modulus` makes it compliant
        match name.rsplit_once('.') {
            Some((item, "bulk_modulus")) => self.info.oil_nodes.iter().any(|(n, _, v)| n == item && v.is_some()),
            _ => false,
        }
    }

    fn simulate(&self, settings: &[Setting], rec: &Recording) -> Result<Recording, String> {
        self.simulate_parts(settings, None, false, rec)
    }

    fn simulate_anchored(
        &self,
        settings: &[Setting],
        anchor: &[Setting],
        rec: &Recording,
    ) -> Result<Recording, String> {
        self.simulate_parts(settings, Some(anchor), false, rec)
    }

    /// A fit of bulk moduli alone (an `oil_compliance` trial on the model before it, its
    /// split-half check) runs the compliant parts with RK4 at the anchor's stable step (smooth
    /// in the modulus); any other fit replays the anchor's ROS2 steps: RK4 costs 2-4.5 times
    /// ROS2, and once a compliance is accepted (a stand-in, as in the heat cases) every later
    /// trial and refit moves its modulus with the rest (the heat case then took minutes).
    fn simulate_fit(
        &self,
        settings: &[Setting],
        anchor: &[Setting],
        free: &[String],
        rec: &Recording,
    ) -> Result<Recording, String> {
        let moduli = !free.is_empty() && free.iter().all(|n| n.ends_with(".bulk_modulus"));
        self.simulate_parts(settings, Some(anchor), moduli, rec)
    }

    fn components(&self) -> Vec<Component> {
        let mut v = Vec::new();
        for a in &self.info.accumulators {
            v.push(Component { name: a.clone(), kind: "accumulator".into() });
        }
        for (c, _, _) in &self.info.cylinders {
            v.push(Component { name: c.clone(), kind: "cylinder".into() });
        }
        for t in &self.info.tanks {
            v.push(Component { name: t.clone(), kind: "tank".into() });
        }
        for (n, k, _) in &self.info.oil_nodes {
            v.push(Component { name: n.clone(), kind: k.to_string() });
        }
        for (b, k, _) in &self.info.branches {
            v.push(Component { name: b.clone(), kind: k.clone() });
        }
        v
    }

    fn regimes(&self, sim: &Recording) -> Vec<Regime> {
        super::regimes::circuit_regimes(
            &self.info.cylinders,
            &self.info.branches,
            &self.info.groups,
            &self.info.chambers,
            sim,
        )
    }

    /// A velocity force table on every cylinder whose velocity the simulation has: knots over
    /// its largest compression rate, values bounded by ten times the force the simulation
    /// shows, scaled by a hundredth of its spread.
    fn discrepancies(&self, sim: &Recording) -> Vec<Discrepancy> {
        let mut out = Vec::new();
        for (c, _, _) in &self.info.cylinders {
            let Some(v) = sim.channel(&format!("{c}.v")) else { continue };
            let vmax = v.values.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            if !(vmax > 0.0) {
                continue;
            }
            let f = sim.channel(&format!("{c}.F")).map(|f| super::regimes::std_dev(&f.values)).unwrap_or(1e3).max(1.0);
            let params = crate::model::VELOCITY_FORCE_FIELDS
                .iter()
                .map(|field| super::calibrate::FitParam {
                    name: format!("{c}.{field}"),
                    start: 0.0,
                    min: -10.0 * f,
                    max: 10.0 * f,
                    scale: 0.01 * f,
                })
                .collect();
            out.push(Discrepancy {
                component: c.clone(),
                description: format!("a force of the compression rate at {c} (a table over +-{vmax:.3} m/s)"),
                fixed: vec![Setting::num(format!("{c}.velocity_force_scale"), vmax)],
                params,
                knots: crate::model::VELOCITY_KNOTS.iter().map(|k| k * vmax).collect(),
                scale: vmax,
            });
        }
        out
    }

    /// Per cylinder whose motion the simulation has: [`cylinder_local_states`].
    fn local_states(&self, sim: &Recording) -> Vec<LocalState> {
        self.info.cylinders.iter().flat_map(|(c, _, _)| cylinder_local_states(c, sim)).collect()
    }

    fn drive_channels(&self, rec: &Recording) -> Vec<String> {
        let mut names = Vec::new();
        for (c, _, _) in &self.info.cylinders {
            for q in ["x", "v"] {
                let n = format!("{c}.{q}");
                if rec.channel(&n).is_some() {
                    names.push(n);
                }
            }
        }
        // every other channel naming a field that can be driven (sim::drive::drive_target):
        // valve currents, pump flows, boundary pressures
        let Ok(c) = self.build(&[]) else { return names };
        for ch in &rec.channels {
            if matches!(sim::drive::drive_target(&c, &ch.name), Ok(Some(_))) && !names.contains(&ch.name) {
                names.push(ch.name.clone());
            }
        }
        names
    }

    fn write(&self, settings: &[Setting], path: &Path) -> Result<(), String> {
        let text =
            std::fs::read_to_string(&self.path).map_err(|e| format!("cannot read `{}`: {e}", self.path.display()))?;
        let file: Arc<str> = Arc::from(self.path.display().to_string());
        let mut root = tree::parse(&file, &text)
            .map_err(|e| format!("{}:{}:{}: {}", self.path.display(), e.line, e.column, e.message))?;
        let src_dir = self.path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let out_dir = path
            .parent()
            .map(|p| if p.as_os_str().is_empty() { Path::new(".") } else { p })
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let all: Vec<Setting> = self.baseline.iter().chain(settings).cloned().collect();
        write_tree(&mut root, &all, &src_dir, &out_dir)?;
        let mut s = String::new();
        s.push_str(&format!(
            "# Written by `hydronet diagnose` from {}: the original circuit with\n",
            self.path.display()
        ));
        s.push_str("# these parameters set (SI values: a bare number is SI):\n");
        for st in &all {
            s.push_str(&format!(
                "#   {} = {}\n",
                st.name,
                if st.flag { (st.value != 0.0).to_string() } else { format!("{}", st.value) }
            ));
        }
        emit(&root, 0, &mut s);
        crate::output::write_atomically(path, |tmp| std::fs::write(tmp, &s))
            .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
        // the file must load
        cm::load_circuit(path).map(|_| ()).map_err(|r| format!("the written model does not load: {r}"))
    }
}

// ---- writing a circuit file with settings -----------------------------------------------

fn loc0() -> Loc {
    let f: Arc<str> = Arc::from("<diagnose>");
    Loc::new(&f, 1, 1)
}

fn key(name: &str) -> Key {
    Key { name: name.to_string(), loc: loc0() }
}

fn map_mut(n: &mut Node) -> Option<&mut Vec<(Key, Node)>> {
    match &mut n.value {
        Value::Map(m) => Some(m),
        _ => None,
    }
}

fn entry<'a>(m: &'a mut Vec<(Key, Node)>, k: &str) -> Option<&'a mut Node> {
    m.iter_mut().find(|(kk, _)| kk.name == k).map(|(_, v)| v)
}

fn put(m: &mut Vec<(Key, Node)>, k: &str, v: Node) {
    m.retain(|(kk, _)| kk.name != k);
    m.push((key(k), v));
}

fn value_node(s: &Setting) -> Node {
    // with its SI unit: a circuit file refuses a bare dimensional number
    let field = s.name.rsplit_once('.').map(|(_, f)| f).unwrap_or(&s.name);
    Node {
        value: if s.flag { Value::Bool(s.value != 0.0) } else { Value::String(cm::params::si_text(field, s.value)) },
        loc: loc0(),
    }
}

/// Relative path from `from_dir` to `target` (both made absolute), or `target` absolute.
fn relative(target: &Path, from_dir: &Path) -> PathBuf {
    let abs = |p: &Path| {
        std::fs::canonicalize(p)
            .unwrap_or_else(|_| std::env::current_dir().map(|d| d.join(p)).unwrap_or(p.to_path_buf()))
    };
    let t = abs(target);
    let f = abs(from_dir);
    let tc: Vec<_> = t.components().collect();
    let fc: Vec<_> = f.components().collect();
    let common = tc.iter().zip(&fc).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return t;
    }
    let mut p = PathBuf::new();
    for _ in common..fc.len() {
        p.push("..");
    }
    for c in &tc[common..] {
        p.push(c);
    }
    p
}

fn write_tree(root: &mut Node, settings: &[Setting], src_dir: &Path, out_dir: &Path) -> Result<(), String> {
    let m = map_mut(root).ok_or("the circuit file is not a mapping")?;
    if let Some(imp) = entry(m, "import").and_then(map_mut) {
        for (_, v) in imp.iter_mut() {
            if let Value::String(p) = &v.value {
                let rel = relative(&src_dir.join(p), out_dir);
                v.value = Value::String(rel.display().to_string());
            }
        }
    }
    for s in settings {
        let (item, field) = s.name.rsplit_once('.').ok_or_else(|| format!("`{}` is not ITEM.FIELD", s.name))?;
        let mut done = false;
        for section in ["nodes", "cylinders", "branches"] {
            let Some(sec) = entry(m, section).and_then(map_mut) else { continue };
            if let Some(it) = entry(sec, item) {
                if let Value::String(kind) = &it.value {
                    let kind = kind.clone();
                    it.value = Value::Map(vec![(key("kind"), Node { value: Value::String(kind), loc: loc0() })]);
                }
                if let Some(im) = map_mut(it) {
                    if section == "nodes" {
                        let kind = entry(im, "kind").and_then(|k| k.as_str().map(str::to_string)).unwrap_or_default();
                        put_node_field(im, &kind, field, value_node(s));
                    } else {
                        put(im, field, value_node(s));
                    }
                    done = true;
                }
                break;
            }
            // a member of a parallel group: GROUP.MEMBER
            if section == "branches" {
                if let Some((g, mem)) = item.split_once('.') {
                    if let Some(gm) = entry(sec, g).and_then(map_mut) {
                        if let Some(mm) =
                            entry(gm, "members").and_then(map_mut).and_then(|ms| entry(ms, mem)).and_then(map_mut)
                        {
                            put(mm, field, value_node(s));
                            done = true;
                        }
                    }
                }
            }
            if done {
                break;
            }
        }
        if done {
            continue;
        }
        // inside an instance: INSTANCE.REST -> set REST.FIELD (the outermost set wins)
        if let Some(inst) = entry(m, "instances").and_then(map_mut) {
            let mut best: Option<usize> = None;
            for (i, (k, _)) in inst.iter().enumerate() {
                if item.starts_with(&format!("{}.", k.name))
                    && best.map(|b| inst[b].0.name.len() < k.name.len()).unwrap_or(true)
                {
                    best = Some(i);
                }
            }
            if let Some(i) = best {
                let rest = &item[inst[i].0.name.len() + 1..];
                let im = map_mut(&mut inst[i].1).ok_or("an instance is not a mapping")?;
                if entry(im, "set").is_none() {
                    im.push((key("set"), Node { value: Value::Map(vec![]), loc: loc0() }));
                }
                let set = entry(im, "set").and_then(map_mut).ok_or("an instance's `set` is not a mapping")?;
                put(set, &format!("{rest}.{field}"), value_node(s));
                done = true;
            }
        }
        if !done {
            return Err(format!("cannot place `{}` in the circuit file", s.name));
        }
    }
    Ok(())
}

fn scalar(v: &Value) -> Option<String> {
    match v {
        Value::Null => Some("null".into()),
        Value::Bool(b) => Some(b.to_string()),
        Value::Number(x) => Some(format!("{x}")),
        Value::String(s) => Some(serde_json::to_string(s).unwrap_or_else(|_| format!("\"{s}\""))),
        _ => None,
    }
}

fn key_text(k: &str) -> String {
    if !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-')) {
        k.to_string()
    } else {
        serde_json::to_string(k).unwrap_or_default()
    }
}

/// Emit a tree as block YAML (scalars and scalar lists inline).
fn emit(n: &Node, indent: usize, out: &mut String) {
    let pad = " ".repeat(indent);
    match &n.value {
        Value::Map(m) => {
            for (k, v) in m {
                match &v.value {
                    Value::Map(mm) if mm.is_empty() => out.push_str(&format!("{pad}{}: {{}}\n", key_text(&k.name))),
                    Value::Map(_) => {
                        out.push_str(&format!("{pad}{}:\n", key_text(&k.name)));
                        emit(v, indent + 2, out);
                    }
                    Value::Seq(s) => {
                        if let Some(flat) = inline_seq(s) {
                            out.push_str(&format!("{pad}{}: {flat}\n", key_text(&k.name)));
                        } else {
                            out.push_str(&format!("{pad}{}:\n", key_text(&k.name)));
                            emit(v, indent + 2, out);
                        }
                    }
                    other => {
                        out.push_str(&format!("{pad}{}: {}\n", key_text(&k.name), scalar(other).unwrap_or_default()))
                    }
                }
            }
        }
        Value::Seq(s) => {
            for it in s {
                match &it.value {
                    Value::Seq(inner) if inline_seq(inner).is_some() => {
                        out.push_str(&format!("{pad}- {}\n", inline_seq(inner).unwrap_or_default()))
                    }
                    Value::Map(_) | Value::Seq(_) => {
                        out.push_str(&format!("{pad}-\n"));
                        emit(it, indent + 2, out);
                    }
                    other => out.push_str(&format!("{pad}- {}\n", scalar(other).unwrap_or_default())),
                }
            }
        }
        other => out.push_str(&format!("{pad}{}\n", scalar(other).unwrap_or_default())),
    }
}

fn inline_seq(s: &[Node]) -> Option<String> {
    let parts: Option<Vec<String>> = s.iter().map(|x| scalar(&x.value)).collect();
    parts.map(|p| format!("[{}]", p.join(", ")))
}

/// The numeric fields of item `item` of a circuit, for a message's help.
pub fn fields_help(c: &Circuit, item: &str) -> String {
    let numeric = |specs: &[crate::components::ParamSpec]| {
        specs
            .iter()
            .filter(|p| !matches!(p.ty, crate::components::ParamType::Table { .. }))
            .map(|p| p.name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    if let Some(b) = c.branch(item) {
        let kind = c.branches[b].kind;
        return format!(
            "branch `{item}` ({kind}) has: {}",
            crate::components::kind(kind).map(|k| numeric(k.params)).unwrap_or_default()
        );
    }
    if let Some(n) = c.node(item) {
        let node = &c.nodes[n];
        let mut list = cm::node_kind_spec(node.kind.name()).map(|k| numeric(k.params)).unwrap_or_default();
        if node.compliance.is_some() {
            list.push_str(", hose_compliance (its compliance block)");
        }
        return format!("node `{item}` ({}) has: {list}", node.kind.name());
    }
    if c.cylinder(item).is_some() {
        return format!("cylinder `{item}` has: {}", numeric(cm::CYLINDER_PARAMS));
    }
    let mut names: Vec<&str> = c
        .nodes
        .iter()
        .map(|n| n.name.as_str())
        .chain(c.branches.iter().map(|b| b.name.as_str()))
        .chain(c.cylinders.iter().map(|x| x.name.as_str()))
        .collect();
    names.sort_unstable();
    match crate::spec::report::closest(item, names.iter().copied()) {
        Some(cl) => format!("`{item}` is not an item of the circuit; did you mean `{cl}`?"),
        None => format!("`{item}` is not an item of the circuit"),
    }
}
