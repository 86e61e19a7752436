//! sin and cos for the integrator's hot path, inlined.
//!
//! The algorithm is fdlibm's (as in FreeBSD's msun and musl): a Cody–Waite reduction by π/2
//! with π/2 split in three 33-bit parts (second and third rounds only when the first cancels
//! too much), then the degree-13 sine and degree-14 cosine kernels on [−π/4, π/4], with their
//! published coefficients. Its error is below 1 ulp. The operations are the reference
//! implementation's, in its order and without fused multiply–adds, so every result is bit for
//! bit musl's `sincos` (the tests check this against the `libm` crate, a port of musl) on every
//! platform: results no longer depend on the system's libm. Beyond |x| ≥ 2²⁰·π/2 (not reached
//! by joint angles and trajectory phases) and for NaN and ±∞, it falls back to `f64::sin_cos`.
//!
//! Against `f64::sin_cos` (a call into the system's libm per angle) it is inlined where the
//! integrator needs it and picks the quadrant without a branch; measured in PERF.md.

/// 1.5·2⁵²: adding and subtracting it rounds a double of magnitude < 2⁵¹ to an integer.
const TOINT: f64 = 1.5 / f64::EPSILON;
/// 2/π.
const INV_PIO2: f64 = f64::from_bits(0x3fe4_5f30_6dc9_c883); // 0.6366197723675814
/// The first 33 bits of π/2, and π/2 minus them.
const PIO2_1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000); // 1.5707963267341256
const PIO2_1T: f64 = f64::from_bits(0x3dd0_b461_1a62_6331); // 6.077100506506192e-11
/// The next 33 bits of π/2, and the rest.
const PIO2_2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000); // 6.077100506303966e-11
const PIO2_2T: f64 = f64::from_bits(0x3ba3_198a_2e03_7073); // 2.0222662487959506e-21
/// The next 33 bits of π/2, and the rest.
const PIO2_3: f64 = f64::from_bits(0x3ba3_198a_2e00_0000); // 2.0222662487111665e-21
const PIO2_3T: f64 = f64::from_bits(0x397b_839a_2520_49c1); // 8.4784276603689e-32

/// Sine kernel coefficients (fdlibm `__kernel_sin`).
const S1: f64 = f64::from_bits(0xbfc5_5555_5555_5549); // -0.16666666666666632
const S2: f64 = f64::from_bits(0x3f81_1111_1110_f8a6); // 0.00833333333332249
const S3: f64 = f64::from_bits(0xbf2a_01a0_19c1_61d5); // -0.0001984126982985795
const S4: f64 = f64::from_bits(0x3ec7_1de3_57b1_fe7d); // 2.7557313707070068e-06
const S5: f64 = f64::from_bits(0xbe5a_e5e6_8a2b_9ceb); // -2.5050760253406863e-08
const S6: f64 = f64::from_bits(0x3de5_d93a_5acf_d57c); // 1.58969099521155e-10

/// Cosine kernel coefficients (fdlibm `__kernel_cos`).
const C1: f64 = f64::from_bits(0x3fa5_5555_5555_554c); // 0.0416666666666666
const C2: f64 = f64::from_bits(0xbf56_c16c_16c1_5177); // -0.001388888888887411
const C3: f64 = f64::from_bits(0x3efa_01a0_19cb_1590); // 2.480158728947673e-05
const C4: f64 = f64::from_bits(0xbe92_7e4f_809c_52ad); // -2.7557314351390663e-07
const C5: f64 = f64::from_bits(0x3e21_ee9e_bdb4_b1c4); // 2.087572321298175e-09
const C6: f64 = f64::from_bits(0xbda8_fae9_be88_38d4); // -1.1359647557788195e-11

/// High word of |x| at and above which the reduction here is not used (2²⁰·π/2).
const HIGH_WORD_LIMIT: u32 = 0x4139_21fb;
/// High word of π/4: at or below it x needs no reduction.
const HIGH_WORD_PIO4: u32 = 0x3fe9_21fb;
/// High word of 2⁻²⁷·√2: below it sin x = x and cos x = 1 to the last bit.
const HIGH_WORD_TINY: u32 = 0x3e46_a09e;

/// sin on [−π/4, π/4] of x + y (y the tail of a reduced argument; `tail` false: y = 0).
#[inline(always)]
fn kernel_sin(x: f64, y: f64, tail: bool) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    if tail {
        x - ((z * (0.5 * y - v * r) - y) - v * S1)
    } else {
        x + v * (S1 + z * r)
    }
}

/// cos on [−π/4, π/4] of x + y.
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// The biased exponent field of `v`.
#[inline(always)]
fn exponent(v: f64) -> i32 {
    ((v.to_bits() >> 52) & 0x7ff) as i32
}

/// (sin x, cos x), bit for bit musl's `sincos(x)` for |x| < 2²⁰·π/2; `f64::sin_cos` beyond
/// and for NaN and ±∞.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let high = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    if high <= HIGH_WORD_PIO4 {
        if high < HIGH_WORD_TINY {
            return (x, 1.0);
        }
        return (kernel_sin(x, 0.0, false), kernel_cos(x, 0.0));
    }
    if high >= HIGH_WORD_LIMIT {
        return x.sin_cos();
    }
    // x = n·π/2 + (y0 + y1), |y0 + y1| ≤ π/4.
    let fnv = x * INV_PIO2 + TOINT - TOINT;
    let n = fnv as i64;
    let mut r = x - fnv * PIO2_1;
    let mut w = fnv * PIO2_1T;
    let mut y0 = r - w;
    let ex = (high >> 20) as i32;
    if ex - exponent(y0) > 16 {
        // x is close to a multiple of π/2: 33 more bits of π/2 (and then 33 more).
        let t = r;
        w = fnv * PIO2_2;
        r = t - w;
        w = fnv * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        if ex - exponent(y0) > 49 {
            let t = r;
            w = fnv * PIO2_3;
            r = t - w;
            w = fnv * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    let s = kernel_sin(y0, y1, true);
    let c = kernel_cos(y0, y1);
    // Quadrant n mod 4 → (s, c), (c, −s), (−s, −c), (−c, s): a swap when n is odd, both signs
    // flipped when bit 1 of n is set, done on the bits (no branch on n).
    let odd = ((n & 1) as u64).wrapping_neg();
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = (sb & !odd) | (cb & odd);
    let cos_bits = (cb & !odd) | ((sb ^ (1 << 63)) & odd);
    let flip = ((n as u64 >> 1) & 1) << 63;
    (
        f64::from_bits(sin_bits ^ flip),
        f64::from_bits(cos_bits ^ flip),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64*: inputs without a dependency.
    struct Rng(u64);
    impl Rng {
        fn unit(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn ulps(a: f64, b: f64) -> u64 {
        if a.to_bits() == b.to_bits() {
            return 0;
        }
        // Distance on the ordered line of doubles.
        let key = |v: f64| {
            let b = v.to_bits() as i64;
            if b < 0 { i64::MIN - b } else { b }
        };
        key(a).abs_diff(key(b))
    }

    fn same_bits(x: f64) {
        let (s, c) = sin_cos(x);
        let (ms, mc) = libm::sincos(x);
        assert!(
            s.to_bits() == ms.to_bits() && c.to_bits() == mc.to_bits(),
            "sin_cos({x:e} = {:#x}) = ({s:e}, {c:e}), musl ({ms:e}, {mc:e})",
            x.to_bits()
        );
    }

    #[test]
    fn bit_for_bit_musl_over_random_arguments_at_every_scale() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        // From the untouched range to the edge of the reduction used here.
        for span in [1e-9, 0.5, 0.8, 2.4, 4.0, 30.0, 1e3, 1e5, 1.6e6] {
            for _ in 0..200_000 {
                same_bits((2.0 * rng.unit() - 1.0) * span);
            }
        }
    }

    #[test]
    fn bit_for_bit_musl_near_multiples_of_half_pi_and_at_the_edges() {
        // Near k·π/2 the first reduction round cancels and the second and third are taken.
        for k in 1..200_000i64 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            for v in [x, -x, x.next_up(), x.next_down()] {
                same_bits(v);
            }
        }
        // Each boundary of the paths, and the values either side of it.
        for high in [HIGH_WORD_TINY, HIGH_WORD_PIO4, HIGH_WORD_LIMIT] {
            let v = f64::from_bits(u64::from(high) << 32);
            for v in [v, v.next_down(), v.next_up(), -v] {
                same_bits(v);
            }
        }
        for v in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            1e-300,
            std::f64::consts::FRAC_PI_4,
        ] {
            same_bits(v);
        }
    }

    #[test]
    fn zero_keeps_its_sign_and_non_finite_gives_nan() {
        let (s, c) = sin_cos(-0.0);
        assert!(s == 0.0 && s.is_sign_negative() && c == 1.0);
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let (s, c) = sin_cos(v);
            assert!(s.is_nan() && c.is_nan(), "{v}");
        }
    }

    #[test]
    fn within_one_ulp_of_the_system_libm_and_of_std_beyond_the_reduction() {
        let mut rng = Rng(42);
        let (mut differ, n) = (0u32, 400_000);
        for i in 0..n {
            let span = if i % 2 == 0 { 3.0 } else { 100.0 };
            let x = (2.0 * rng.unit() - 1.0) * span;
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            let worst = ulps(s, ls).max(ulps(c, lc));
            assert!(
                worst <= 1,
                "sin_cos({x:e}) is {worst} ulp from the system's"
            );
            differ += u32::from(worst > 0);
        }
        // Both are below 1 ulp; they differ by one in a small share of cases.
        assert!(differ < n / 5, "{differ} of {n} differ");
        for x in [1.7e6, -1e9, 1e300] {
            let (s, c) = sin_cos(x);
            assert_eq!((s.to_bits(), c.to_bits()), {
                let (a, b) = x.sin_cos();
                (a.to_bits(), b.to_bits())
            });
        }
    }
}
