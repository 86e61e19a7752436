//! The PD-like Sugeno fuzzy controller (paper §3.1, SPEC §4).
//!
//! Inputs `x = Ge·em` and `y = Gde·ėm`, each clamped to [−1, 1] (shoulders), are fuzzified by `n`
//! evenly spaced triangular labels (n = 7: NB NM NS ZO PS PM PB). Rule (i, j), with label indices
//! i, j ∈ −h..h (h = (n − 1)/2), fires the output singleton `clamp(i + j, −h, h) / h` (paper
//! Table 1, the standard diagonal table). Product inference and the weighted average give
//!
//! ```text
//! τf = Gu · Σ μi(x) μj(y) clamp(i + j, −h, h)/h      (the μ form a partition of unity)
//! ```
//!
//! which is exactly `Gu (x + y) = Gu Ge em + Gu Gde ėm` wherever no active rule saturates, so the
//! dynamic gains are `k1 = Gu·Ge` and `k2 = Gu·Gde`.

use serde::{Deserialize, Serialize};

/// Gains and label count of the fuzzy controller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuzzyParams {
    /// Input scaling of em (1/rad): em = ±1/Ge maps to the edge of the universe.
    pub ge: f64,
    /// Input scaling of ėm (s/rad).
    pub gde: f64,
    /// Output scaling (N·m): the largest output magnitude.
    pub gu: f64,
    /// Number of labels per input, odd, ≥ 3 (the paper uses 7).
    #[serde(default = "default_labels")]
    pub labels: usize,
}

fn default_labels() -> usize {
    7
}

impl FuzzyParams {
    /// Proportional dynamic gain k1 = Gu·Ge (N·m/rad).
    pub fn k1(&self) -> f64 {
        self.gu * self.ge
    }

    /// Derivative dynamic gain k2 = Gu·Gde (N·m·s/rad).
    pub fn k2(&self) -> f64 {
        self.gu * self.gde
    }

    /// Evaluates the normalised surface at scaled inputs `x`, `y` (clamped to [−1, 1]); in [−1, 1].
    #[inline]
    pub fn normalised(&self, x: f64, y: f64) -> f64 {
        let h = ((self.labels.max(3) - 1) / 2) as i64;
        let (ia, fa) = fuzzify(x, h);
        let (ib, fb) = fuzzify(y, h);
        let rule = |i: i64, j: i64| (i + j).clamp(-h, h) as f64;
        let s = (1.0 - fa) * (1.0 - fb) * rule(ia, ib)
            + (1.0 - fa) * fb * rule(ia, ib + 1)
            + fa * (1.0 - fb) * rule(ia + 1, ib)
            + fa * fb * rule(ia + 1, ib + 1);
        s / h as f64
    }

    /// The controller output τf(em, ėm) (N·m).
    #[inline]
    pub fn eval(&self, em: f64, emd: f64) -> f64 {
        self.gu * self.normalised(self.ge * em, self.gde * emd)
    }

    /// The surface on an `nx × ny` grid over the input universe, em ∈ [−1/Ge, 1/Ge] along x and
    /// ėm ∈ [−1/Gde, 1/Gde] along y. Row-major with row 0 at the *lowest* ėm; values in N·m.
    pub fn surface(&self, nx: usize, ny: usize) -> Surface {
        let (em_max, emd_max) = (1.0 / self.ge, 1.0 / self.gde);
        let coord = |i: usize, n: usize| {
            if n <= 1 {
                0.0
            } else {
                -1.0 + 2.0 * i as f64 / (n - 1) as f64
            }
        };
        let mut values = Vec::with_capacity(nx * ny);
        for r in 0..ny {
            for c in 0..nx {
                values.push(self.gu * self.normalised(coord(c, nx), coord(r, ny)));
            }
        }
        Surface {
            nx,
            ny,
            em_max,
            emd_max,
            gu: self.gu,
            values,
        }
    }
}

/// The active lower label (index in −h..h−1) and the fraction towards the next one.
#[inline]
fn fuzzify(x: f64, h: i64) -> (i64, f64) {
    let x = if x.is_nan() { 0.0 } else { x.clamp(-1.0, 1.0) };
    let u = (x + 1.0) * h as f64; // 0 ..= 2h
    // u ≥ 0, so truncation is the floor (and needs no libm call on baseline x86-64).
    let a = (u as i64).min(2 * h - 1);
    (a - h, u - a as f64)
}

/// A sampled rule surface (see [`FuzzyParams::surface`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Columns (em axis).
    pub nx: usize,
    /// Rows (ėm axis).
    pub ny: usize,
    /// Half-range of em (rad).
    pub em_max: f64,
    /// Half-range of ėm (rad/s).
    pub emd_max: f64,
    /// Output scale: values lie in [−gu, gu] (N·m).
    pub gu: f64,
    /// Row-major values, row 0 at ėm = −emd_max, column 0 at em = −em_max (N·m).
    pub values: Vec<f64>,
}

impl Surface {
    /// Value at column `c` (em) and row `r` (ėm).
    pub fn at(&self, c: usize, r: usize) -> f64 {
        self.values[r * self.nx + c]
    }
}

impl FuzzyParams {
    /// The rules that fire at (em, ėm): each as (label of em, label of ėm), 0-based from the
    /// most negative, with its strength μi(x)·μj(y). At most four (two labels per input); rules
    /// of strength 0 are left out. The rule of (i, j) is index `i·labels + j` in
    /// [`crate::fis::SugenoSystem::from_fuzzy`]'s table.
    pub fn active_rules(&self, em: f64, emd: f64) -> ([(usize, usize, f64); 4], usize) {
        let h = ((self.labels.max(3) - 1) / 2) as i64;
        let (ia, fa) = fuzzify(self.ge * em, h);
        let (ib, fb) = fuzzify(self.gde * emd, h);
        let mut out = [(0, 0, 0.0); 4];
        let mut n = 0;
        for (di, wa) in [(0, 1.0 - fa), (1, fa)] {
            for (dj, wb) in [(0, 1.0 - fb), (1, fb)] {
                let w = wa * wb;
                if w > 0.0 {
                    out[n] = ((ia + h + di) as usize, (ib + h + dj) as usize, w);
                    n += 1;
                }
            }
        }
        (out, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const F: FuzzyParams = FuzzyParams {
        ge: 20.0,
        gde: 2.0,
        gu: 300.0,
        labels: 7,
    };

    #[test]
    fn centre_is_exactly_linear() {
        // Wherever the active labels satisfy |i + j| ≤ 3 the surface is Gu (x + y).
        for &(x, y) in &[
            (0.1, 0.2),
            (-0.3, 0.25),
            (0.0, -0.6),
            (0.66, -0.66),
            (0.3, 0.3),
        ] {
            let v = F.normalised(x, y);
            assert!((v - (x + y)).abs() < 1e-12, "x={x} y={y} v={v}");
        }
        let em = 0.004;
        let emd = -0.03;
        let expect = F.k1() * em + F.k2() * emd;
        assert!((F.eval(em, emd) - expect).abs() < 1e-9);
    }

    #[test]
    fn saturates_at_gu() {
        assert!((F.eval(1.0, 10.0) - 300.0).abs() < 1e-12);
        assert!((F.eval(-1.0, -10.0) + 300.0).abs() < 1e-12);
        // Beyond the shoulders the input is clamped: same output.
        assert_eq!(F.eval(0.05, 0.5), F.eval(10.0, 0.5));
        // The rule table saturates well before x + y = 2.
        assert!((F.normalised(0.9, 0.9) - 1.0).abs() < 1e-12);
        for i in -10..=10 {
            for j in -10..=10 {
                let v = F.normalised(i as f64 / 5.0, j as f64 / 5.0);
                assert!(v.abs() <= 1.0 + 1e-12);
            }
        }
    }

    #[test]
    fn surface_axes_are_not_transposed() {
        let f = FuzzyParams {
            ge: 10.0,
            gde: 1.0,
            gu: 100.0,
            labels: 7,
        };
        let s = f.surface(5, 3);
        assert_eq!(s.values.len(), 15);
        // Column 4 is em = +0.1 (x = 1), row 1 is ėm = 0 (y = 0): Gu·1.
        assert!((s.at(4, 1) - 100.0).abs() < 1e-9);
        // Column 3 is x = 0.5, row 0 is y = −1: −0.5 → −50.
        assert!((s.at(3, 0) + 50.0).abs() < 1e-9);
        assert!((s.em_max - 0.1).abs() < 1e-15 && (s.emd_max - 1.0).abs() < 1e-15);
    }
}
