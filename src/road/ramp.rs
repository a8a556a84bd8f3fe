//! The ramp of thesis section 5 (figure 5.1): on a flat road, a ramp 6 m long rising
//! progressively to 25 cm, which ends at its crest with a vertical drop back to the road, so
//! that a truck at 77 km/h leaves the ground.
//!
//! **Owns:** the ramp's geometry. **Must not:** know the vehicle.
//!
//! # Geometry
//! With `s = x - start` the distance from the foot of the ramp, `L` its length, `H` its
//! height and `p` the exponent:
//!
//! ```text
//! h(x) = 0                          s < 0           (flat road before)
//! h(x) = H (s / L)^p                0 <= s <= L     (progressive rise, crest H at s = L)
//! h(x) = H (1 - (s - L) / fall)     L < s < L+fall  (only if fall > 0)
//! h(x) = 0                          beyond          (a vertical drop when fall = 0)
//! ```
//!
//! The thesis says only that the ramp "progressively increases" to 25 cm over 6 m; the
//! default `p = 2` (a parabola: zero slope at the foot, slope rising linearly to `2 H / L =
//! 0.083` at the crest) is hydronet's choice for "progressive", marked as an assumption. The
//! height is the same across the whole width (both wheel tracks meet the ramp at once).
//!
//! # Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `start` | m | 30 m | distance from the road's start to the foot of the ramp |
//! | `length` | m | 6 m | horizontal length of the rise |
//! | `height` | m | 25 cm | height of the crest |
//! | `exponent` | - | 2 | shape exponent `p` (1: straight wedge), 1 to 10 |
//! | `fall` | m | 0 m | horizontal length of the descent after the crest (0: vertical drop) |
//! | `road_length` | m | start + length + fall + 100 m | length of the road (flat after the ramp) |

use super::Road;
use crate::components::{ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// Parameters of a `kind: ramp` road (see the module doc).
pub static PARAMS: &[ParamSpec] = &[
    ParamSpec::quantity(
        "start",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(30.0),
        "distance from the road's start to the foot of the ramp",
    )
    .bounded(0.0, 1e6),
    ParamSpec::positive(
        "length",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(6.0),
        "horizontal length of the rise (thesis: 6 m)",
    ),
    ParamSpec::positive("height", Dim::LENGTH, "cm", ParamDefault::Value(0.25), "height of the crest (thesis: 25 cm)"),
    ParamSpec::quantity(
        "exponent",
        Dim::DIMENSIONLESS,
        "-",
        ParamDefault::Value(2.0),
        "shape exponent p of h = H (s/L)^p (1: straight wedge, 2: parabola)",
    )
    .bounded(1.0, 10.0),
    ParamSpec::quantity(
        "fall",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(0.0),
        "horizontal length of the descent after the crest (0: vertical drop)",
    )
    .bounded(0.0, 1e6),
    ParamSpec::positive(
        "road_length",
        Dim::LENGTH,
        "m",
        ParamDefault::Optional,
        "length of the road; default: start + length + fall + 100 m",
    ),
];

/// Flat road after the ramp when `road_length` is not given, m.
pub const DEFAULT_RUN_OUT: f64 = 100.0;

/// The thesis's ramp (section 5, figure 5.1); see the module doc for the geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct Ramp {
    /// Foot of the ramp, m from the road's start.
    pub start: f64,
    /// Horizontal length of the rise, m.
    pub length: f64,
    /// Crest height, m.
    pub height: f64,
    /// Shape exponent `p`, -.
    pub exponent: f64,
    /// Horizontal length of the descent after the crest, m (0: vertical drop).
    pub fall: f64,
    /// Length of the whole road, m.
    pub road_length: f64,
}

impl Default for Ramp {
    /// The thesis's ramp: 30 m of flat road, 6 m rising parabolically to 25 cm, a vertical
    /// drop, 100 m of flat road.
    fn default() -> Self {
        Ramp { start: 30.0, length: 6.0, height: 0.25, exponent: 2.0, fall: 0.0, road_length: 136.0 }
    }
}

impl Ramp {
    /// Build from checked parameters (each within its bounds); complains about combinations.
    pub fn from_params(p: &Params) -> Result<Ramp, ParamError> {
        let (start, length, height, exponent, fall) =
            (p.num("start"), p.num("length"), p.num("height"), p.num("exponent"), p.num("fall"));
        let end = start + length + fall;
        let road_length = p.opt_num("road_length").unwrap_or(end + DEFAULT_RUN_OUT);
        if road_length < end {
            return Err(ParamError {
                param: "road_length",
                message: format!("the road is {road_length} m long but the ramp ends at {end} m"),
                help: "make road_length at least start + length + fall, or leave it out".into(),
            });
        }
        Ok(Ramp { start, length, height, exponent, fall, road_length })
    }

    /// Distance along the road of the crest (and of the drop when `fall` is 0), m.
    pub fn crest(&self) -> f64 {
        self.start + self.length
    }

    /// Slope `dh/dx` at `x` (-); 0 on the flat parts and, at a vertical drop, 0 beyond it.
    pub fn slope(&self, x: f64) -> f64 {
        let s = x - self.start;
        if s < 0.0 {
            0.0
        } else if s <= self.length {
            let u = s / self.length;
            // the default exponent 2 without powf (the hot path: the tyre's dh/dt)
            let up = if self.exponent == 2.0 { u } else { u.powf(self.exponent - 1.0) };
            self.exponent * self.height / self.length * up
        } else if s < self.length + self.fall {
            -self.height / self.fall
        } else {
            0.0
        }
    }
}

impl Road for Ramp {
    #[inline]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN `x` must take the flat branch
    fn height(&self, x: f64, _y: f64) -> f64 {
        let s = x - self.start;
        if !(s >= 0.0) {
            return 0.0;
        }
        if s <= self.length {
            let u = s / self.length;
            // the default exponent 2 without powf (the hot path)
            return if self.exponent == 2.0 { self.height * u * u } else { self.height * u.powf(self.exponent) };
        }
        let d = s - self.length;
        if d < self.fall {
            self.height * (1.0 - d / self.fall)
        } else {
            0.0
        }
    }
    fn gradient(&self, x: f64, _y: f64) -> (f64, f64) {
        (self.slope(x), 0.0)
    }
    /// The foot, the crest (a vertical drop when `fall` is 0) and the end of the fall.
    fn next_breakpoint(&self, x: f64, _y: f64) -> Option<f64> {
        let end = self.start + self.length + self.fall;
        [self.start, self.start + self.length, end].into_iter().find(|&b| b > x)
    }
    // the road's length, not the ramp's (`self.length`)
    #[allow(clippy::misnamed_getters)]
    fn length(&self) -> f64 {
        self.road_length
    }
}
