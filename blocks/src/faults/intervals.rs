//! [`Intervals`]: when a fault is active, `from <= t < to` for one of its `[from, to]` pairs.

use pa_graph_engine::ParamError;

/// Time intervals (s), checked: finite, `from < to`, sorted and disjoint.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Intervals(Vec<[f64; 2]>);

impl Intervals {
    /// Checks `pairs` (named `param` in errors).
    pub fn new(param: &str, pairs: &[[f64; 2]]) -> Result<Self, ParamError> {
        let mut last = f64::NEG_INFINITY;
        for &[a, b] in pairs {
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(ParamError::new(
                    param,
                    format!("each interval is [from, to] with from < to, got [{a}, {b}]"),
                ));
            }
            if a < last {
                return Err(ParamError::new(
                    param,
                    format!("intervals must be sorted and disjoint, [{a}, {b}] overlaps"),
                ));
            }
            last = b;
        }
        Ok(Self(pairs.to_vec()))
    }

    /// The whole run.
    pub fn always() -> Self {
        Self(vec![[f64::NEG_INFINITY, f64::INFINITY]])
    }

    /// True if `t` lies in one of the intervals.
    pub fn active(&self, t: f64) -> bool {
        self.0.iter().any(|&[a, b]| t >= a && t < b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn active_inside_half_open_intervals() {
        let i = Intervals::new("intervals", &[[1.0, 2.0], [3.0, 3.5]]).unwrap();
        assert!(
            !i.active(0.99) && i.active(1.0) && i.active(1.99) && !i.active(2.0) && i.active(3.2) && !i.active(4.0)
        );
        assert!(Intervals::always().active(-1e9));
        assert!(Intervals::new("x", &[[2.0, 1.0]]).is_err());
        assert!(Intervals::new("x", &[[1.0, 3.0], [2.0, 4.0]]).is_err());
        assert!(Intervals::new("x", &[[f64::NAN, 1.0]]).is_err());
    }
}
