//! The FNN compensator of one joint on L lanes: `Fnn::step` (the fused forward pass and
//! update, `fnn.update = before`) operation for operation. Every lane has the same p; its
//! weights, centres, widths and rates are its own.

use super::arm::gather;
use super::simd::Lane;
use crate::sim::fastmath::lane_math::exp_lanes;
use crate::sim::fnn::{Fnn, FnnParams, MAX_P};

const MAX_RULES: usize = MAX_P * MAX_P;

/// One joint's networks, one per lane.
pub struct FnnLanes<V> {
    p: usize,
    scale: [V; 2],
    w: [V; MAX_RULES],
    m: [[V; MAX_P]; 2],
    sigma: [[V; MAX_P]; 2],
    prev_w: [V; MAX_RULES],
    prev_m: [[V; MAX_P]; 2],
    prev_sigma: [[V; MAX_P]; 2],
    has_prev: bool,
    /// μw, μm, μσ (η / max(k1², MIN_POSITIVE)), k1, k2/dt and σmin.
    mu: [V; 3],
    k1: V,
    c: V,
    sigma_min: V,
    /// Lane-wise: every parameter finite after the last step (`Fnn::stepped_finite`).
    pub finite: V,
}

/// What a lane's network learns from (`Teach`) besides L.
#[derive(Clone, Copy)]
pub struct TeachGains {
    /// k1.
    pub k1: f64,
    /// k2.
    pub k2: f64,
    /// dt (s).
    pub dt: f64,
}

impl<V: Lane> FnnLanes<V> {
    /// Fresh networks (`Fnn::new`) for lanes whose parameters are `params(i)`.
    pub fn new(params: impl Fn(usize) -> (FnnParams, TeachGains)) -> Self {
        let nets: Vec<(Fnn, FnnParams, TeachGains)> = (0..V::L)
            .map(|i| {
                let (p, g) = params(i);
                (Fnn::new(&p), p, g)
            })
            .collect();
        let z = V::splat(0.0);
        let mut f = FnnLanes {
            p: nets[0].0.p,
            scale: [0, 1].map(|j| gather(|i| nets[i].0.input_scale[j])),
            w: [z; MAX_RULES],
            m: [[z; MAX_P]; 2],
            sigma: [[z; MAX_P]; 2],
            prev_w: [z; MAX_RULES],
            prev_m: [[z; MAX_P]; 2],
            prev_sigma: [[z; MAX_P]; 2],
            has_prev: false,
            mu: [0, 1, 2].map(|r| {
                gather(|i| {
                    let (_, p, g) = &nets[i];
                    let k1sq = (g.k1 * g.k1).max(f64::MIN_POSITIVE);
                    [p.eta_w, p.eta_m, p.eta_sigma][r] / k1sq
                })
            }),
            k1: gather(|i| nets[i].2.k1),
            c: gather(|i| nets[i].2.k2 / nets[i].2.dt),
            sigma_min: gather(|i| nets[i].1.sigma_min),
            finite: gather(|i| f64::from_bits(if nets[i].0.is_finite() { u64::MAX } else { 0 })),
        };
        for k in 0..MAX_RULES {
            f.w[k] = gather(|i| nets[i].0.w[k]);
        }
        for a in 0..2 {
            for j in 0..MAX_P {
                f.m[a][j] = gather(|i| nets[i].0.m[a][j]);
                f.sigma[a][j] = gather(|i| nets[i].0.sigma[a][j]);
            }
        }
        f
    }

    /// τfn at (em, ėm) with the parameters before the update, and the update from L
    /// (`Fnn::step` with `FnnUpdate::Before`); p's of the presets by code of their own size.
    #[inline(always)]
    pub fn step(&mut self, em: V, emd: V, l: V) -> V {
        match self.p {
            2 => self.fused::<2>(em, emd, l),
            3 => self.fused::<3>(em, emd, l),
            5 => self.fused::<5>(em, emd, l),
            7 => self.fused::<7>(em, emd, l),
            _ => self.fused::<MAX_P>(em, emd, l),
        }
    }

    /// The memberships of both inputs, u = (x − m)/σ and 1/σ (`fused` in `fnn`).
    #[inline(always)]
    fn gaussians<const N: usize>(&self, p: usize, x: [V; 2]) -> [[[V; N]; 2]; 3] {
        let z = V::splat(0.0);
        let (mut mu, mut u, mut inv) = ([[z; N]; 2], [[z; N]; 2], [[z; N]; 2]);
        for i in 0..2 {
            for j in 0..p {
                inv[i][j] = V::splat(1.0) / self.sigma[i][j];
                u[i][j] = (x[i] - self.m[i][j]) * inv[i][j];
                mu[i][j] = exp_lanes(-u[i][j] * u[i][j]);
            }
        }
        [mu, u, inv]
    }

    #[inline(always)]
    fn fused<const N: usize>(&mut self, em: V, emd: V, l: V) -> V {
        let p = if N == MAX_P { self.p } else { N };
        let (lw, lm, ls) = (self.mu[0] * l, self.mu[1] * l, self.mu[2] * l);
        let first = !self.has_prev;
        self.has_prev = true;
        let x = [self.scale[0] * em, self.scale[1] * emd];
        let [mu, u, inv] = self.gaussians::<N>(p, x);
        let z = V::splat(0.0);
        let mut nonfinite = z;
        let mut s = [[z; N]; 2];
        let mut out = z;
        for a in 0..p {
            for b in 0..p {
                let k = a * p + b;
                let y3 = mu[0][a] * mu[1][b];
                let w = self.w[k];
                let wy = w * y3;
                out = out + wy;
                s[0][a] = s[0][a] + wy;
                s[1][b] = s[1][b] + wy;
                let g_prev = if first { y3 } else { self.prev_w[k] };
                self.prev_w[k] = y3;
                let w = w + lw * (self.k1 * y3 + self.c * (y3 - g_prev));
                self.w[k] = w;
                nonfinite = nonfinite + zero_if_finite(w);
            }
        }
        let two = V::splat(2.0);
        for i in 0..2 {
            for j in 0..p {
                let sg = self.sigma[i][j];
                let gm = s[i][j] * two * u[i][j] * inv[i][j];
                let gs = gm * u[i][j];
                let (pm, ps) = if first {
                    (gm, gs)
                } else {
                    (self.prev_m[i][j], self.prev_sigma[i][j])
                };
                self.prev_m[i][j] = gm;
                self.prev_sigma[i][j] = gs;
                let m = self.m[i][j] + lm * (self.k1 * gm + self.c * (gm - pm));
                let sg = sg + ls * (self.k1 * gs + self.c * (gs - ps));
                // f64::max: the larger, and σmin when sg is NaN.
                let sg = sg.gt(self.sigma_min).select(sg, self.sigma_min);
                self.m[i][j] = m;
                self.sigma[i][j] = sg;
                nonfinite = nonfinite + (zero_if_finite(m) + zero_if_finite(sg));
            }
        }
        self.finite = nonfinite.eq(z);
        out
    }
}

/// v − v: +0 on a finite lane, NaN on one that is not (as `fnn::zero_if_finite`).
#[inline(always)]
#[allow(clippy::eq_op)] // v − v is the point
fn zero_if_finite<V: Lane>(v: V) -> V {
    v - v
}

/// `v` with lane i set to x.
#[inline]
fn with_lane<V: Lane>(v: V, i: usize, x: f64) -> V {
    let mut a = [0.0; 4];
    v.store(&mut a);
    a[i] = x;
    V::load(&a)
}

impl<V: Lane> FnnLanes<V> {
    /// Lane i's weights, centres and widths as `fresh`'s (its rates are kept).
    pub fn reset_lane(&mut self, i: usize, fresh: &Fnn) {
        for k in 0..MAX_RULES {
            self.w[k] = with_lane(self.w[k], i, fresh.w[k]);
            self.prev_w[k] = with_lane(self.prev_w[k], i, 0.0);
        }
        for a in 0..2 {
            for j in 0..MAX_P {
                self.m[a][j] = with_lane(self.m[a][j], i, fresh.m[a][j]);
                self.sigma[a][j] = with_lane(self.sigma[a][j], i, fresh.sigma[a][j]);
                self.prev_m[a][j] = with_lane(self.prev_m[a][j], i, 0.0);
                self.prev_sigma[a][j] = with_lane(self.prev_sigma[a][j], i, 0.0);
            }
        }
        self.finite = with_lane(self.finite, i, f64::from_bits(u64::MAX));
    }
}
