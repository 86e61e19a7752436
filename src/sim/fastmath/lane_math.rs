//! [`super::sin_cos`] and [`super::exp`] on L lanes at once, bit for bit: the same IEEE
//! operations in the same order on every lane (the lane engine, `sim::lanes`). The per-lane
//! branches of the scalar code become masks: the reduction's quadrant and the small-argument
//! kernel are selected per lane; the rare paths (|x| below 2⁻²⁷ or beyond 2²⁰·π/2, NaN, ±∞, a
//! second round of the reduction; exp beyond |x| ≤ 700) run the scalar function on each lane
//! of that one vector.

use super::{
    C1, C2, C3, C4, C5, C6, EXP_SHIFT, EXP_TAB, HIGH_WORD_LIMIT, HIGH_WORD_PIO4, HIGH_WORD_TINY,
    INV_LN2_N, INV_PIO2, LN2_HI_N, LN2_LO_N, PIO2_1, PIO2_1T, S1, S2, S3, S4, S5, S6, TOINT, exp,
    sin_cos,
};
use crate::sim::lanes::simd::Lane;

/// The widest lane type's lane count.
const MAX_L: usize = 4;

#[inline(always)]
fn k<V: Lane>(c: f64) -> V {
    V::splat(c)
}

/// fdlibm's sine kernel with the reduction's tail (`tail` in the scalar kernel).
#[inline(always)]
fn kernel_sin_tail<V: Lane>(x: V, y: V) -> V {
    let z = x * x;
    let w = z * z;
    let r = k::<V>(S2) + z * (k::<V>(S3) + z * k(S4)) + z * w * (k::<V>(S5) + z * k(S6));
    let v = z * x;
    x - ((z * (k::<V>(0.5) * y - v * r) - y) - v * k(S1))
}

/// The sine kernel without a tail (|x| ≤ π/4, no reduction).
#[inline(always)]
fn kernel_sin_plain<V: Lane>(x: V) -> V {
    let z = x * x;
    let w = z * z;
    let r = k::<V>(S2) + z * (k::<V>(S3) + z * k(S4)) + z * w * (k::<V>(S5) + z * k(S6));
    let v = z * x;
    x + v * (k::<V>(S1) + z * r)
}

#[inline(always)]
fn kernel_cos<V: Lane>(x: V, y: V) -> V {
    let z = x * x;
    let w = z * z;
    let r = z * (k::<V>(C1) + z * (k::<V>(C2) + z * k(C3)))
        + w * w * (k::<V>(C4) + z * (k::<V>(C5) + z * k(C6)));
    let hz = k::<V>(0.5) * z;
    let w = k::<V>(1.0) - hz;
    w + (((k::<V>(1.0) - w) - hz) + (z * r - x * y))
}

/// |x| at and above which the reduction here is not used (high word `HIGH_WORD_LIMIT`).
const LIMIT: f64 = f64::from_bits((HIGH_WORD_LIMIT as u64) << 32);
/// |x| below which sin x = x (high word below `HIGH_WORD_TINY`).
const TINY: f64 = f64::from_bits((HIGH_WORD_TINY as u64) << 32);
/// |x| below which no reduction is needed (high word at most `HIGH_WORD_PIO4`).
const PIO4_ABOVE: f64 = f64::from_bits((HIGH_WORD_PIO4 as u64 + 1) << 32);
/// 2⁻¹⁶.
const TWO_M16: f64 = 1.0 / 65536.0;

/// (sin x, cos x) of every lane, bit for bit [`super::sin_cos`] of each. The scalar tests on
/// the high word and the exponents are the same tests on magnitudes: high < h ⟺ |x| <
/// from_bits(h·2³²), and exponent(y0) ≥ e − 16 ⟺ |y0| ≥ 2^(e − 1023 − 16).
#[inline(always)]
pub fn sin_cos_lanes<V: Lane>(x: V) -> (V, V) {
    let (ones, none) = (k::<V>(f64::from_bits(u64::MAX)), k::<V>(0.0));
    let ax = x.abs();
    let small = ax.lt(k(PIO4_ABOVE));
    let z = x * k(INV_PIO2) + k(TOINT);
    let fnv = z - k(TOINT);
    let r = x - fnv * k(PIO2_1);
    let w = fnv * k(PIO2_1T);
    let y0 = r - w;
    // One round of the reduction is enough (the scalar code's ex − exponent(y0) ≤ 16).
    let one_round = y0.abs().ge(ax.exp_floor() * k(TWO_M16));
    let in_range = ax.ge(k(TINY)).select(ax.lt(k(LIMIT)), none);
    if !in_range.select(small.select(ones, one_round), none).all() {
        let mut xs = [0.0; MAX_L];
        x.store(&mut xs);
        return rare_sin_cos(&xs[..V::L]);
    }
    let y0 = small.select(x, y0);
    let y1 = small.select(none, (r - y0) - w);
    let s = small.select(kernel_sin_plain(x), kernel_sin_tail(y0, y1));
    let c = kernel_cos(y0, y1);
    // Quadrant n mod 4 (0 where no reduction was needed).
    let (odd, flip) = V::quadrant(small.select(k(TOINT), z));
    let (sn, cs) = (odd.select(c, s), odd.select(-s, c));
    (flip.select(-sn, sn), flip.select(-cs, cs))
}

#[cold]
#[inline(never)]
fn rare_sin_cos_arrays(xs: &[f64], s: &mut [f64; MAX_L], c: &mut [f64; MAX_L]) {
    for (i, &x) in xs.iter().enumerate() {
        (s[i], c[i]) = sin_cos(x);
    }
}

#[inline(always)]
fn rare_sin_cos<V: Lane>(xs: &[f64]) -> (V, V) {
    let (mut s, mut c) = ([0.0; MAX_L], [0.0; MAX_L]);
    rare_sin_cos_arrays(xs, &mut s, &mut c);
    (V::load(&s), V::load(&c))
}

/// e^x of every lane, bit for bit [`super::exp`] of each.
#[inline(always)]
pub fn exp_lanes<V: Lane>(x: V) -> V {
    // |x| ≤ 700 as |x| < the next double above 700 (false for NaN, as the scalar test).
    let inline = x.abs().lt(k(f64::from_bits(700f64.to_bits() + 1)));
    if !inline.all() {
        return rare_exp(x);
    }
    let z = x * k(INV_LN2_N) + k(EXP_SHIFT);
    let kd = z - k(EXP_SHIFT);
    let r = (x - kd * k(LN2_HI_N)) - kd * k(LN2_LO_N);
    let mut zs = [0.0; MAX_L];
    z.store(&mut zs);
    let (mut his, mut los, mut scales) = ([0.0; MAX_L], [0.0; MAX_L], [0.0; MAX_L]);
    for i in 0..V::L {
        let kk = zs[i].to_bits() as i64 - EXP_SHIFT.to_bits() as i64;
        let (hb, lb) = EXP_TAB[(kk & 127) as usize];
        his[i] = f64::from_bits(hb);
        los[i] = f64::from_bits(lb);
        scales[i] = f64::from_bits(((1023 + (kk >> 7)) as u64) << 52);
    }
    let (hi, lo) = (V::load(&his), V::load(&los));
    let r2 = r * r;
    let p = r
        + (r2 * (k::<V>(0.5) + r * k(1.0 / 6.0))
            + (r2 * r2) * (k::<V>(1.0 / 24.0) + r * k(1.0 / 120.0)));
    let y = hi + (lo + hi * p);
    y * V::load(&scales)
}

#[cold]
#[inline(never)]
fn rare_exp_arrays(xs: &mut [f64]) {
    for v in xs {
        *v = exp(*v);
    }
}

#[inline(always)]
fn rare_exp<V: Lane>(x: V) -> V {
    let mut xs = [0.0; MAX_L];
    x.store(&mut xs);
    rare_exp_arrays(&mut xs[..V::L]);
    V::load(&xs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wide::{f64x2, f64x4};

    fn args() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            1e-300,
            -1e-9,
            0.2,
            -std::f64::consts::FRAC_PI_4,
            0.7853981633974484,
            1.0,
            -2.9,
            std::f64::consts::PI,
            1e5,
            2e6,
            -7.5e12,
            650.0,
            -699.9,
            700.0,
            700.1,
            -745.0,
            1e308,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        // Near multiples of π/2 (the reduction's second round), and a spread.
        for n in 1..40 {
            v.push(n as f64 * std::f64::consts::FRAC_PI_2);
        }
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..4000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            v.push((2.0 * u - 1.0) * [0.5, 3.0, 40.0, 800.0][(s % 4) as usize]);
        }
        v
    }

    fn check<V: Lane>() {
        let xs = args();
        for chunk in xs.chunks(V::L) {
            if chunk.len() < V::L {
                continue;
            }
            let x = V::load(chunk);
            let (s, c) = sin_cos_lanes(x);
            let e = exp_lanes(x);
            for (i, &xi) in chunk.iter().enumerate() {
                let (ws, wc) = sin_cos(xi);
                assert_eq!(
                    s.lane(i).to_bits(),
                    ws.to_bits(),
                    "sin {xi:e}, L = {}",
                    V::L
                );
                assert_eq!(
                    c.lane(i).to_bits(),
                    wc.to_bits(),
                    "cos {xi:e}, L = {}",
                    V::L
                );
                assert_eq!(
                    e.lane(i).to_bits(),
                    exp(xi).to_bits(),
                    "exp {xi:e}, L = {}",
                    V::L
                );
            }
        }
    }

    #[test]
    fn every_lane_is_bit_for_bit_the_scalar_function() {
        check::<f64>();
        check::<f64x2>();
        check::<f64x4>();
        // Offsets of the chunks: every argument in every lane position.
        let xs = args();
        for shift in 1..4 {
            for chunk in xs[shift..].chunks(4).filter(|c| c.len() == 4) {
                let (s, _) = sin_cos_lanes(f64x4::from(<[f64; 4]>::try_from(chunk).unwrap()));
                for (i, &xi) in chunk.iter().enumerate() {
                    assert_eq!(s.lane(i).to_bits(), sin_cos(xi).0.to_bits(), "{xi:e}");
                }
            }
        }
        let _ = f64x2::ZERO;
    }
}
