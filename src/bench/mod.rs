//! Component-bench recordings: reading them, identifying component parameters from them, and
//! replaying them through a component law.
//!
//! **Owns:** the bench CSV format ([`BenchData`]), the identification recipes of thesis
//! chapter 4 ([`fit`]), the replay of recorded conditions through a law ([`replay`]) with
//! its summary figures, the measured-versus-modelled plots ([`plot_replay`]) and the
//! component file that a fit writes ([`FittedComponent::to_yaml`]).
//! **Must not:** know circuits or the network. A replay drives one law with the recorded
//! flow and current, exactly as the bench drove the part.
//!
//! # Identification recipes (thesis chapter 4)
//! | kind | recipe |
//! |---|---|
//! | `loss`, `elbow`, `fitting`, `connector` | `K` by weighted least squares on eq. 2.23 over the sweep (section 4.4), refined on the law |
//! | `hose` | wall friction (`friction_scale` on the Blasius/laminar law) from the bare hose; connector `K` from with-connectors minus bare |
//! | `check_valve` | `a_max`, `q_open`, `p_crack` of eqs. 4.1-4.2 by least squares on the forward sweep; seat leakage from the reverse rows |
//! | `nc_valve` | area at each current from the lowest constant-flow test by eq. 4.3; `a_max` from the fully open tests; extra opening by flow (table 4.1) from the higher flows; then a joint least-squares refinement |
//! | `relief_valve` | crack pressure and nominal opening per current and the extra opening by flow (table 4.3) by variable projection on the steady tests, refined jointly; overshoot gain and time constant from the flow step (figure 4.15) |
//!
//! Least squares weigh each point by the bench's noise (0.5 % of reading plus 0.02 bar),
//! with the hand-written bounded Levenberg-Marquardt of [`lm`].

mod data;
mod fit;
pub mod lm;
mod plot;
mod replay;
mod yaml;

pub use data::{BenchData, BenchRow, Column};
pub use fit::fit;
pub use plot::plot_replay;
pub use replay::{drop_at, drop_near, replay, step_metrics, ReplayLaw, ReplayPoint, ReplayReport, StepMetrics};

use crate::components::{self, BranchLaw, KindSpec, ParamValue, Params};

/// Everything that can go wrong reading, fitting or replaying bench data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BenchError {
    #[error("cannot read bench file `{path}`: {message}")]
    Io { path: String, message: String },
    #[error("{path}: no header row; a bench file has `#` metadata lines, then a header such as `flow_lpm,dp_bar`, then data")]
    NoHeader { path: String },
    #[error("{path}:{line}: unknown column `{column}`; bench files record flow_lpm, dp_bar, current_ma and time_s")]
    UnknownColumn { path: String, line: usize, column: String },
    #[error("{path}:{line}: column `{column}` is in `{unit}`, but hydronet reads this quantity as `{expected}`; convert the column and rename it `{expected}`")]
    WrongUnit { path: String, line: usize, column: String, unit: String, expected: String },
    #[error("{path}:{line}: the header has no `{column}` column")]
    MissingColumn { path: String, line: usize, column: String },
    #[error("{path}:{line}: column `{column}` appears twice")]
    DuplicateColumn { path: String, line: usize, column: String },
    #[error("{path}:{line}: `{text}` in column `{column}` is not a finite number")]
    NotANumber { path: String, line: usize, column: String, text: String },
    #[error("{path}:{line}: the row has {found} cells, but the header has {expected}")]
    RowLength { path: String, line: usize, found: usize, expected: usize },
    #[error("{path}: no data rows after the header")]
    NoData { path: String },
    #[error("{path}: metadata `# {key}: {value}` is not a number")]
    BadMetadata { path: String, key: String, value: String },
    #[error("{path}: metadata `# {key}:` is needed for this fit but missing")]
    MissingMetadata { path: String, key: String },
    #[error("unknown component kind `{0}`")]
    UnknownKind(String),
    #[error("cannot identify a `{kind}`: {reason}")]
    Fit { kind: String, reason: String },
    #[error("parameters of `{kind}` rejected: `{param}`: {message}")]
    Params { kind: String, param: String, message: String },
    #[error("cannot write `{path}`: {message}")]
    Write { path: String, message: String },
}

/// A component identified from bench recordings: what `hydronet bench fit` writes.
#[derive(Clone, Debug)]
pub struct FittedComponent {
    /// The part's name, from the files' `# component:` line.
    pub name: String,
    pub kind: &'static KindSpec,
    /// Every parameter of the kind (defaults filled in), SI.
    pub params: Params,
    /// The recordings it was identified from, as `bench/FILE.csv`.
    pub identified_from: Vec<String>,
    pub description: String,
}

impl FittedComponent {
    /// The quasi-static law of the component.
    pub fn law(&self) -> Result<Box<dyn BranchLaw>, BenchError> {
        build_law(self.kind, &self.params)
    }

    /// Replay a recording through this component (with the overshoot dynamics of a relief
    /// valve on time series, and without connectors on a bare-hose recording).
    pub fn replay(&self, data: &BenchData) -> Result<ReplayReport, BenchError> {
        replay_params(self.kind.name, &self.params, data)
    }

    /// The component file (flat YAML mapping, numbers with units).
    pub fn to_yaml(&self) -> String {
        yaml::component_yaml(self)
    }

    /// Write [`FittedComponent::to_yaml`] to `path`.
    pub fn write(&self, path: impl AsRef<std::path::Path>) -> Result<(), BenchError> {
        let path = path.as_ref();
        std::fs::write(path, self.to_yaml())
            .map_err(|e| BenchError::Write { path: path.display().to_string(), message: e.to_string() })
    }
}

fn build_law(kind: &KindSpec, params: &Params) -> Result<Box<dyn BranchLaw>, BenchError> {
    (kind.build)(params).map_err(|e| BenchError::Params {
        kind: kind.name.to_string(),
        param: e.param.to_string(),
        message: e.message,
    })
}

/// Replay a recording through the component `kind` with `params` (as read from a component
/// file): builds the law, time-marches a relief valve's overshoot on a time series, and
/// replays a hose spec without its connectors on a bare-hose recording.
pub fn replay_params(kind: &str, params: &Params, data: &BenchData) -> Result<ReplayReport, BenchError> {
    let spec = components::kind(kind).ok_or_else(|| BenchError::UnknownKind(kind.to_string()))?;
    let perr = |e: components::ParamError| BenchError::Params {
        kind: kind.to_string(),
        param: e.param.to_string(),
        message: e.message,
    };
    match kind {
        "relief_valve" => {
            let v = components::relief_valve::from_params(params).map_err(perr)?;
            Ok(replay(&v, data))
        }
        "hose" if data.is_bare_hose() => {
            let mut p = params.clone();
            p.set("connectors", ParamValue::Number(0.0));
            let h = components::hose::from_params(&p).map_err(perr)?;
            Ok(replay(&h as &dyn BranchLaw, data))
        }
        _ => {
            let law = build_law(spec, params)?;
            Ok(replay(&law, data))
        }
    }
}

/// Parameters of `kind` with every default filled in and `given` values set: the form the
/// YAML reader hands a constructor.
pub(crate) fn complete_params(kind: &KindSpec, given: &[(&str, ParamValue)]) -> Params {
    let mut p = Params::default();
    for spec in kind.params {
        if let Some((_, v)) = given.iter().find(|(n, _)| *n == spec.name) {
            p.set(spec.name, v.clone());
            continue;
        }
        match spec.default {
            components::ParamDefault::Value(v) => p.set(spec.name, ParamValue::Number(v)),
            components::ParamDefault::Bool(b) => p.set(spec.name, ParamValue::Bool(b)),
            _ => {}
        }
    }
    p
}

/// The parts of the damper manifold and its tubing recorded in `bench/`, with the kind each
/// is identified as and its recordings: the components shipped in `components/PART.yaml`.
pub const SHIPPED_PARTS: &[(&str, &str, &[&str])] = &[
    ("cv1", "check_valve", &["cv1_steady.csv"]),
    ("nc2", "nc_valve", &["nc2_steady.csv"]),
    ("nc3", "nc_valve", &["nc3_steady.csv"]),
    ("prv4", "relief_valve", &["prv4_steady.csv", "prv4_flowstep_400ma_100lpm.csv"]),
    ("prv5", "relief_valve", &["prv5_steady.csv", "prv5_flowstep_400ma_100lpm.csv"]),
    ("elbow_A", "elbow", &["elbow_A_steady.csv"]),
    ("elbow_B", "elbow", &["elbow_B_steady.csv"]),
    ("fitting_A", "fitting", &["fitting_A_steady.csv"]),
    ("fitting_B", "fitting", &["fitting_B_steady.csv"]),
    ("hose_A", "hose", &["hose_A_bare_steady.csv", "hose_A_with_connectors_steady.csv"]),
    ("hose_B", "hose", &["hose_B_bare_steady.csv", "hose_B_with_connectors_steady.csv"]),
];
