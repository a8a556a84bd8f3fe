//! One-dimensional lookup tables: linear interpolation between points, held constant beyond
//! the first and last point (as Simulink's lookup blocks with clamping, which the thesis's
//! valve models use for opening area against current, figures 4.4 and 4.10).

/// Points `(x, y)` with strictly increasing `x`, in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    xs: Vec<f64>,
    ys: Vec<f64>,
}

/// Why a list of points is not a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("a table needs at least one point")]
    Empty,
    #[error("x values must increase strictly, but point {index} has x = {x} after {prev}")]
    NotIncreasing { index: usize, x: f64, prev: f64 },
    #[error("point {index} is not finite")]
    NotFinite { index: usize },
}

impl Table {
    pub fn new(points: Vec<(f64, f64)>) -> Result<Table, TableError> {
        if points.is_empty() {
            return Err(TableError::Empty);
        }
        for (i, p) in points.iter().enumerate() {
            if !(p.0.is_finite() && p.1.is_finite()) {
                return Err(TableError::NotFinite { index: i });
            }
            if i > 0 && p.0 <= points[i - 1].0 {
                return Err(TableError::NotIncreasing { index: i, x: p.0, prev: points[i - 1].0 });
            }
        }
        let (xs, ys) = points.into_iter().unzip();
        Ok(Table { xs, ys })
    }

    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.xs.iter().copied().zip(self.ys.iter().copied())
    }

    pub fn len(&self) -> usize {
        self.xs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.xs.is_empty()
    }

    pub fn max_y(&self) -> f64 {
        self.ys.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    pub fn min_y(&self) -> f64 {
        self.ys.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Value and slope at `x`. The slope is zero beyond the ends; at a breakpoint the slope of
    /// the segment to the right is returned.
    #[inline]
    pub fn eval(&self, x: f64) -> (f64, f64) {
        let n = self.xs.len();
        if n == 1 || x <= self.xs[0] {
            return (self.ys[0], 0.0);
        }
        if x >= self.xs[n - 1] {
            return (self.ys[n - 1], 0.0);
        }
        // partition_point: first index with xs[i] > x
        let i = self.xs.partition_point(|&xi| xi <= x);
        let (x0, x1, y0, y1) = (self.xs[i - 1], self.xs[i], self.ys[i - 1], self.ys[i]);
        let slope = (y1 - y0) / (x1 - x0);
        (y0 + slope * (x - x0), slope)
    }

    pub fn value(&self, x: f64) -> f64 {
        self.eval(x).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_and_clamps() {
        let t = Table::new(vec![(0.0, 1.0), (1.0, 3.0), (3.0, 3.0)]).unwrap();
        assert_eq!(t.eval(-1.0), (1.0, 0.0));
        assert_eq!(t.eval(0.5), (2.0, 2.0));
        assert_eq!(t.eval(2.0), (3.0, 0.0));
        assert_eq!(t.eval(9.0), (3.0, 0.0));
    }

    #[test]
    fn rejects_unsorted_points() {
        assert!(matches!(Table::new(vec![(0.0, 1.0), (0.0, 2.0)]), Err(TableError::NotIncreasing { index: 1, .. })));
        assert!(matches!(Table::new(vec![]), Err(TableError::Empty)));
    }
}
