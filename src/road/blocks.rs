//! The blocked road of thesis section 6.8 (figure 6.12): rectangular blocks 1 m long and
//! 10 cm high, every 10 m in each wheel track, the left and right tracks alternating, over
//! 200 m of road.
//!
//! **Owns:** the blocked road's geometry. **Must not:** know the vehicle.
//!
//! # Geometry
//! Left-track blocks start at `x = first + i spacing`, right-track blocks at
//! `x = first + offset + i spacing` (`i = 0, 1, ...`), each `block_length` long and `height`
//! high with vertical faces (the thesis's tyre is a point contact that does not envelop the
//! block, section 6.8), as long as the block ends within `road_length`. Laterally, a block
//! covers `|y - track_width/2| <= block_width/2` (left) or `|y + track_width/2| <=
//! block_width/2` (right); with the default `block_width = track_width` the left blocks cover
//! `0 <= y <= track_width` and the right ones `-track_width <= y <= 0`, so any wheel at
//! `|y|` up to the track width meets its own side's blocks (the sign of `y` decides the track).
//! Figure 6.12 shows the first blocks between 8 and 22 m, alternating; hence the defaults
//! `first = 10 m`, `offset = 5 m` (half the spacing), which are hydronet's reading of the
//! figure.
//!
//! # Parameters
//! | name | unit | default | meaning |
//! |---|---|---|---|
//! | `first` | m | 10 m | start of the first left-track block |
//! | `spacing` | m | 10 m | distance between blocks in one track (thesis: 10 m) |
//! | `offset` | m | 5 m | shift of the right-track blocks after the left ones |
//! | `block_length` | m | 1 m | length of a block (thesis: 1 m) |
//! | `height` | m | 10 cm | height of a block (thesis: 10 cm) |
//! | `road_length` | m | 200 m | length of the road (thesis: 200 m) |
//! | `track_width` | m | 2.10 m | distance between the wheel tracks' centres (table 3.1) |
//! | `block_width` | m | = track_width | lateral width of a block, centred on its track |

use super::Road;
use crate::components::{ParamDefault, ParamError, ParamSpec, Params};
use crate::units::Dim;

/// Parameters of a `kind: blocks` road (see the module doc).
pub static PARAMS: &[ParamSpec] = &[
    ParamSpec::quantity("first", Dim::LENGTH, "m", ParamDefault::Value(10.0), "start of the first left-track block")
        .bounded(0.0, 1e6),
    ParamSpec::positive(
        "spacing",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(10.0),
        "distance between blocks in one track (thesis: 10 m)",
    ),
    ParamSpec::quantity(
        "offset",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(5.0),
        "shift of the right-track blocks after the left ones",
    )
    .bounded(0.0, 1e6),
    ParamSpec::positive("block_length", Dim::LENGTH, "m", ParamDefault::Value(1.0), "length of a block (thesis: 1 m)"),
    ParamSpec::positive("height", Dim::LENGTH, "cm", ParamDefault::Value(0.10), "height of a block (thesis: 10 cm)"),
    ParamSpec::positive(
        "road_length",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(200.0),
        "length of the road (thesis: 200 m)",
    ),
    ParamSpec::positive(
        "track_width",
        Dim::LENGTH,
        "m",
        ParamDefault::Value(2.10),
        "distance between the wheel tracks' centres (thesis table 3.1: 2.10 m)",
    ),
    ParamSpec::positive(
        "block_width",
        Dim::LENGTH,
        "m",
        ParamDefault::Optional,
        "lateral width of a block centred on its track; default: track_width",
    ),
];

/// The blocked road of section 6.8; see the module doc for the geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct Blocks {
    /// Start of the first left-track block, m.
    pub first: f64,
    /// Distance between blocks in one track, m.
    pub spacing: f64,
    /// Shift of the right-track blocks after the left ones, m.
    pub offset: f64,
    /// Length of a block, m.
    pub block_length: f64,
    /// Height of a block, m.
    pub height: f64,
    /// Length of the road, m.
    pub road_length: f64,
    /// Distance between the track centres, m.
    pub track_width: f64,
    /// Lateral width of a block, m.
    pub block_width: f64,
    /// Number of blocks in the left and right tracks (derived).
    counts: [usize; 2],
}

impl Default for Blocks {
    /// The thesis's blocked road with hydronet's reading of figure 6.12 for the placement.
    fn default() -> Self {
        Blocks::new(10.0, 10.0, 5.0, 1.0, 0.10, 200.0, 2.10, 2.10).expect("defaults are valid")
    }
}

impl Blocks {
    /// Build from geometry (SI); see the module doc for the meaning of each argument.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        first: f64,
        spacing: f64,
        offset: f64,
        block_length: f64,
        height: f64,
        road_length: f64,
        track_width: f64,
        block_width: f64,
    ) -> Result<Blocks, ParamError> {
        let bad =
            |param: &'static str, message: String, help: &str| Err(ParamError { param, message, help: help.into() });
        if block_length >= spacing || block_length.is_nan() {
            return bad(
                "block_length",
                format!("blocks {block_length} m long every {spacing} m would touch"),
                "make block_length shorter than spacing",
            );
        }
        let count = |start: f64| -> usize {
            if start + block_length > road_length {
                0
            } else {
                ((road_length - block_length - start) / spacing).floor() as usize + 1
            }
        };
        let counts = [count(first), count(first + offset)];
        if counts[0] == 0 {
            return bad(
                "road_length",
                format!("no block fits on a road {road_length} m long starting at {first} m"),
                "make road_length longer or first smaller",
            );
        }
        Ok(Blocks { first, spacing, offset, block_length, height, road_length, track_width, block_width, counts })
    }

    /// Build from checked parameters.
    pub fn from_params(p: &Params) -> Result<Blocks, ParamError> {
        let tw = p.num("track_width");
        Blocks::new(
            p.num("first"),
            p.num("spacing"),
            p.num("offset"),
            p.num("block_length"),
            p.num("height"),
            p.num("road_length"),
            tw,
            p.opt_num("block_width").unwrap_or(tw),
        )
    }

    /// Number of blocks in the left (`left = true`) or right track.
    pub fn count(&self, left: bool) -> usize {
        self.counts[usize::from(!left)]
    }

    /// Start of block `i` of a track, m (`None` past the last block).
    pub fn block_start(&self, left: bool, i: usize) -> Option<f64> {
        (i < self.count(left)).then_some(self.first + if left { 0.0 } else { self.offset } + i as f64 * self.spacing)
    }

    /// Height of one track's blocks at `x`, m.
    #[inline]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN `x` must take the flat branch
    fn track(&self, left: bool, x: f64) -> f64 {
        let s = x - self.first - if left { 0.0 } else { self.offset };
        if !(s >= 0.0) {
            return 0.0;
        }
        let i = (s / self.spacing).floor();
        if i >= self.counts[usize::from(!left)] as f64 {
            return 0.0;
        }
        if s - i * self.spacing < self.block_length {
            self.height
        } else {
            0.0
        }
    }
}

impl Road for Blocks {
    #[inline]
    fn height(&self, x: f64, y: f64) -> f64 {
        let half = 0.5 * self.track_width;
        let w = 0.5 * self.block_width;
        let left = y >= 0.0;
        let dy = if left { y - half } else { y + half };
        if dy.abs() > w {
            return 0.0;
        }
        self.track(left, x)
    }
    fn length(&self) -> f64 {
        self.road_length
    }
    /// The blocks are flat on top with vertical faces: zero slope everywhere (the faces are
    /// jumps, reported by [`Road::next_breakpoint`]).
    fn gradient(&self, _x: f64, _y: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
    /// The next block face (start or end) in the track under `y`; none off the blocks' width.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn next_breakpoint(&self, x: f64, y: f64) -> Option<f64> {
        let half = 0.5 * self.track_width;
        let left = y >= 0.0;
        let dy = if left { y - half } else { y + half };
        if dy.abs() > 0.5 * self.block_width {
            return None;
        }
        let base = self.first + if left { 0.0 } else { self.offset };
        let n = self.counts[usize::from(!left)];
        let s = x - base;
        if !(s >= 0.0) {
            return (n > 0).then_some(base);
        }
        let i = (s / self.spacing).floor() as usize;
        if i >= n {
            return None;
        }
        let start = base + i as f64 * self.spacing;
        let end = start + self.block_length;
        if end > x {
            if start > x {
                return Some(start);
            }
            return Some(end);
        }
        (i + 1 < n).then(|| base + (i + 1) as f64 * self.spacing).filter(|&b| b > x)
    }
}
