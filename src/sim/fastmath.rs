//! sin, cos and exp for the simulation's hot paths, inlined.
//!
//! **sin and cos.**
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
//! integrator needs it and picks the quadrant without a branch; measured in
//! docs/performance.md.
//!
//! **exp** (the FNN's Gaussians): a table of 2^(j/128) and a degree-5 polynomial, below 0.52
//! ulp (the budget is at [`exp_inline`]); within 1 ulp of FreeBSD msun's (the `libm` crate's) and
//! of the system's, and equal to glibc's in all but about 0.1 % of arguments (tests).
//! Batched per input with [`exp_lanes`], it costs less than the 2p calls into the system's
//! libm it replaces.

pub(crate) mod lane_math;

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

/// One more round of the reduction from the previous remainder `t`, with the next 33 bits of
/// π/2 (`part`) and the rest (`tail`): the new (r, w, y0 = r − w).
#[inline(always)]
fn next_round(fnv: f64, t: f64, part: f64, tail: f64) -> (f64, f64, f64) {
    let p = fnv * part;
    let r = t - p;
    let w = fnv * tail - ((t - r) - p);
    (r, w, r - w)
}

/// (sin x, cos x), bit for bit musl's `sincos(x)` for |x| < 2²⁰·π/2; the platform's
/// `f64::sin_cos` beyond and for NaN and ±∞ (see the branch for why not the `libm` crate's).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    sin_cos_with::<false>(x)
}

/// [`sin_cos`], bit for bit, with its rare path kept behind its branch. `f64::sin_cos` is an
/// intrinsic the optimiser may compute ahead of the branch that needs it: in the one-plant RK4
/// step it did, a `sincos` call for every angle, its result unused. Kept behind an
/// opaque value it cannot move; where the code around is larger (two plants or more) that costs
/// registers instead, so each caller takes the one measured faster (docs/performance.md).
#[inline(always)]
pub fn sin_cos_kept(x: f64) -> (f64, f64) {
    sin_cos_with::<true>(x)
}

#[inline(always)]
fn sin_cos_with<const KEPT: bool>(x: f64) -> (f64, f64) {
    let high = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    if high <= HIGH_WORD_PIO4 {
        if high < HIGH_WORD_TINY {
            return (x, 1.0);
        }
        return (kernel_sin(x, 0.0, false), kernel_cos(x, 0.0));
    }
    if high >= HIGH_WORD_LIMIT {
        // The platform's sincos (an intrinsic) on this rare path: as a call to the `libm`
        // crate's the run costs 4.8 % more instructions (146.97 M against 154.07 M for
        // case1-m2-3, callgrind), the call's clobbers spilling the hot path's registers.
        return if KEPT {
            std::hint::black_box(x).sin_cos()
        } else {
            x.sin_cos()
        };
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
        (r, w, y0) = next_round(fnv, r, PIO2_2, PIO2_2T);
        if ex - exponent(y0) > 49 {
            (r, w, y0) = next_round(fnv, r, PIO2_3, PIO2_3T);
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

/// ln 2 / 128 in two parts: 35 significant bits (so k·LN2_HI_N is exact for |k| < 2¹⁸), and the
/// rest.
const LN2_HI_N: f64 = f64::from_bits(0x3f76_2e42_fef8_0000); // 0.005415212347998022
const LN2_LO_N: f64 = f64::from_bits(0x3d41_cf79_abc9_e3b4); // 1.2655086083325438e-13
/// 128 / ln 2.
const INV_LN2_N: f64 = f64::from_bits(0x4067_1547_652b_82fe); // 184.6649652337873
/// 2^(j/128) for j = 0..128 as (head, tail) bit patterns: the head the nearest double, the tail
/// the nearest double to the rest. Generated with Python's `decimal` at 60 digits:
/// `t = (Decimal(j) / 128 * Decimal(2).ln()).exp(); hi = float(t); lo = float(t - Decimal(hi))`.
const EXP_TAB: [(u64, u64); 128] = [
    (0x3ff0000000000000, 0x0000000000000000),
    (0x3ff0163da9fb3335, 0x3c9b61299ab8cdb7),
    (0x3ff02c9a3e778061, 0xbc719083535b085d),
    (0x3ff04315e86e7f85, 0xbc90a31c1977c96e),
    (0x3ff059b0d3158574, 0x3c8d73e2a475b465),
    (0x3ff0706b29ddf6de, 0xbc8c91dfe2b13c27),
    (0x3ff0874518759bc8, 0x3c6186be4bb284ff),
    (0x3ff09e3ecac6f383, 0x3c91487818316136),
    (0x3ff0b5586cf9890f, 0x3c98a62e4adc610b),
    (0x3ff0cc922b7247f7, 0x3c901edc16e24f71),
    (0x3ff0e3ec32d3d1a2, 0x3c403a1727c57b53),
    (0x3ff0fb66affed31b, 0xbc6b9bedc44ebd7b),
    (0x3ff11301d0125b51, 0xbc96c51039449b3a),
    (0x3ff12abdc06c31cc, 0xbc51b514b36ca5c7),
    (0x3ff1429aaea92de0, 0xbc932fbf9af1369e),
    (0x3ff15a98c8a58e51, 0x3c82406ab9eeab0a),
    (0x3ff172b83c7d517b, 0xbc819041b9d78a76),
    (0x3ff18af9388c8dea, 0xbc911023d1970f6c),
    (0x3ff1a35beb6fcb75, 0x3c8e5b4c7b4968e4),
    (0x3ff1bbe084045cd4, 0xbc995386352ef607),
    (0x3ff1d4873168b9aa, 0x3c9e016e00a2643c),
    (0x3ff1ed5022fcd91d, 0xbc91df98027bb78c),
    (0x3ff2063b88628cd6, 0x3c8dc775814a8495),
    (0x3ff21f49917ddc96, 0x3c82a97e9494a5ee),
    (0x3ff2387a6e756238, 0x3c99b07eb6c70573),
    (0x3ff251ce4fb2a63f, 0x3c8ac155bef4f4a4),
    (0x3ff26b4565e27cdd, 0x3c82bd339940e9d9),
    (0x3ff284dfe1f56381, 0xbc9a4c3a8c3f0d7e),
    (0x3ff29e9df51fdee1, 0x3c8612e8afad1255),
    (0x3ff2b87fd0dad990, 0xbc410adcd6381aa4),
    (0x3ff2d285a6e4030b, 0x3c90024754db41d5),
    (0x3ff2ecafa93e2f56, 0x3c71ca0f45d52383),
    (0x3ff306fe0a31b715, 0x3c86f46ad23182e4),
    (0x3ff32170fc4cd831, 0x3c8a9ce78e18047c),
    (0x3ff33c08b26416ff, 0x3c932721843659a6),
    (0x3ff356c55f929ff1, 0xbc8b5cee5c4e4628),
    (0x3ff371a7373aa9cb, 0xbc963aeabf42eae2),
    (0x3ff38cae6d05d866, 0xbc9e958d3c9904bd),
    (0x3ff3a7db34e59ff7, 0xbc75e436d661f5e3),
    (0x3ff3c32dc313a8e5, 0xbc9efff8375d29c3),
    (0x3ff3dea64c123422, 0x3c8ada0911f09ebc),
    (0x3ff3fa4504ac801c, 0xbc97d023f956f9f3),
    (0x3ff4160a21f72e2a, 0xbc5ef3691c309278),
    (0x3ff431f5d950a897, 0xbc81c7dde35f7999),
    (0x3ff44e086061892d, 0x3c489b7a04ef80d0),
    (0x3ff46a41ed1d0057, 0x3c9c944bd1648a76),
    (0x3ff486a2b5c13cd0, 0x3c73c1a3b69062f0),
    (0x3ff4a32af0d7d3de, 0x3c99cb62f3d1be56),
    (0x3ff4bfdad5362a27, 0x3c7d4397afec42e2),
    (0x3ff4dcb299fddd0d, 0x3c98ecdbbc6a7833),
    (0x3ff4f9b2769d2ca7, 0xbc94b309d25957e3),
    (0x3ff516daa2cf6642, 0xbc8f768569bd93ef),
    (0x3ff5342b569d4f82, 0xbc807abe1db13cad),
    (0x3ff551a4ca5d920f, 0xbc8d689cefede59b),
    (0x3ff56f4736b527da, 0x3c99bb2c011d93ad),
    (0x3ff58d12d497c7fd, 0x3c8295e15b9a1de8),
    (0x3ff5ab07dd485429, 0x3c96324c054647ad),
    (0x3ff5c9268a5946b7, 0x3c3c4b1b816986a2),
    (0x3ff5e76f15ad2148, 0x3c9ba6f93080e65e),
    (0x3ff605e1b976dc09, 0xbc93e2429b56de47),
    (0x3ff6247eb03a5585, 0xbc9383c17e40b497),
    (0x3ff6434634ccc320, 0xbc8c483c759d8933),
    (0x3ff6623882552225, 0xbc9bb60987591c34),
    (0x3ff68155d44ca973, 0x3c6038ae44f73e65),
    (0x3ff6a09e667f3bcd, 0xbc9bdd3413b26456),
    (0x3ff6c012750bdabf, 0xbc72895667ff0b0d),
    (0x3ff6dfb23c651a2f, 0xbc6bbe3a683c88ab),
    (0x3ff6ff7df9519484, 0xbc883c0f25860ef6),
    (0x3ff71f75e8ec5f74, 0xbc816e4786887a99),
    (0x3ff73f9a48a58174, 0xbc90a8d96c65d53c),
    (0x3ff75feb564267c9, 0xbc90245957316dd3),
    (0x3ff780694fde5d3f, 0x3c9866b80a02162d),
    (0x3ff7a11473eb0187, 0xbc841577ee04992f),
    (0x3ff7c1ed0130c132, 0x3c9f124cd1164dd6),
    (0x3ff7e2f336cf4e62, 0x3c705d02ba15797e),
    (0x3ff80427543e1a12, 0xbc927c86626d972b),
    (0x3ff82589994cce13, 0xbc9d4c1dd41532d8),
    (0x3ff8471a4623c7ad, 0xbc88d684a341cdfb),
    (0x3ff868d99b4492ed, 0xbc9fc6f89bd4f6ba),
    (0x3ff88ac7d98a6699, 0x3c9994c2f37cb53a),
    (0x3ff8ace5422aa0db, 0x3c96e9f156864b27),
    (0x3ff8cf3216b5448c, 0xbc70d55e32e9e3aa),
    (0x3ff8f1ae99157736, 0x3c85cc13a2e3976c),
    (0x3ff9145b0b91ffc6, 0xbc9dd6792e582524),
    (0x3ff93737b0cdc5e5, 0xbc675fc781b57ebc),
    (0x3ff95a44cbc8520f, 0xbc764b7c96a5f039),
    (0x3ff97d829fde4e50, 0xbc9d185b7c1b85d1),
    (0x3ff9a0f170ca07ba, 0xbc9173bd91cee632),
    (0x3ff9c49182a3f090, 0x3c7c7c46b071f2be),
    (0x3ff9e86319e32323, 0x3c7824ca78e64c6e),
    (0x3ffa0c667b5de565, 0xbc9359495d1cd533),
    (0x3ffa309bec4a2d33, 0x3c96305c7ddc36ab),
    (0x3ffa5503b23e255d, 0xbc9d2f6edb8d41e1),
    (0x3ffa799e1330b358, 0x3c9bcb7ecac563c7),
    (0x3ffa9e6b5579fdbf, 0x3c90fac90ef7fd31),
    (0x3ffac36bbfd3f37a, 0xbc8f9234cae76cd0),
    (0x3ffae89f995ad3ad, 0x3c97a1cd345dcc81),
    (0x3ffb0e07298db666, 0xbc9bdef54c80e425),
    (0x3ffb33a2b84f15fb, 0xbc62805e3084d708),
    (0x3ffb59728de5593a, 0xbc9c71dfbbba6de3),
    (0x3ffb7f76f2fb5e47, 0xbc75584f7e54ac3b),
    (0x3ffba5b030a1064a, 0xbc9efcd30e54292e),
    (0x3ffbcc1e904bc1d2, 0x3c823dd07a2d9e84),
    (0x3ffbf2c25bd71e09, 0xbc9efdca3f6b9c73),
    (0x3ffc199bdd85529c, 0x3c811065895048dd),
    (0x3ffc40ab5fffd07a, 0x3c9b4537e083c60a),
    (0x3ffc67f12e57d14b, 0x3c92884dff483cad),
    (0x3ffc8f6d9406e7b5, 0x3c71acbc48805c44),
    (0x3ffcb720dcef9069, 0x3c7503cbd1e949db),
    (0x3ffcdf0b555dc3fa, 0xbc8dd83b53829d72),
    (0x3ffd072d4a07897c, 0xbc9cbc3743797a9c),
    (0x3ffd2f87080d89f2, 0xbc9d487b719d8578),
    (0x3ffd5818dcfba487, 0x3c82ed02d75b3707),
    (0x3ffd80e316c98398, 0xbc911ec18beddfe8),
    (0x3ffda9e603db3285, 0x3c9c2300696db532),
    (0x3ffdd321f301b460, 0x3c92da5778f018c3),
    (0x3ffdfc97337b9b5f, 0xbc91a5cd4f184b5c),
    (0x3ffe264614f5a129, 0xbc97b627817a1496),
    (0x3ffe502ee78b3ff6, 0x3c839e8980a9cc8f),
    (0x3ffe7a51fbc74c83, 0x3c92d522ca0c8de2),
    (0x3ffea4afa2a490da, 0xbc9e9c23179c2893),
    (0x3ffecf482d8e67f1, 0xbc9c93f3b411ad8c),
    (0x3ffefa1bee615a27, 0x3c9dc7f486a4b6b0),
    (0x3fff252b376bba97, 0x3c93a1a5bf0d8e43),
    (0x3fff50765b6e4540, 0x3c99d3e12dd8a18b),
    (0x3fff7bfdad9cbe14, 0xbc9dbb12d006350a),
    (0x3fffa7c1819e90d8, 0x3c874853f3a5931e),
    (0x3fffd3c22b8f71f1, 0x3c62eb74966579e7),
];

/// 1.5·2⁵² as the rounding shift of the exponential's reduction.
const EXP_SHIFT: f64 = 1.5 / f64::EPSILON;

/// e^x on the inline path, |x| ≤ 700: x = (128·e + j)·ln2/128 + r with |r| ≤ ln2/256, then
/// e^x = 2^e · 2^(j/128) · e^r, e^r − 1 by its degree-5 Taylor polynomial.
///
/// Error budget (relative): the table entry, 2⁻¹⁰⁶; the polynomial's truncation,
/// r⁶/720 < 5.5e-19; r itself (k·LN2_HI_N exact, the subtraction of k·LN2_LO_N rounded) and the
/// tail lo + hi·p, each below 2⁻⁵³·0.003; then one rounding of the sum: below 0.52 ulp in all.
#[inline(always)]
fn exp_inline(x: f64) -> f64 {
    let z = x * INV_LN2_N + EXP_SHIFT;
    // z = 1.5·2⁵² + k exactly, so k is the difference of the bit patterns.
    let k = z.to_bits() as i64 - EXP_SHIFT.to_bits() as i64;
    let kd = z - EXP_SHIFT;
    let r = (x - kd * LN2_HI_N) - kd * LN2_LO_N;
    let (hb, lb) = EXP_TAB[(k & 127) as usize];
    let (hi, lo) = (f64::from_bits(hb), f64::from_bits(lb));
    let r2 = r * r;
    let p = r + (r2 * (0.5 + r * (1.0 / 6.0)) + (r2 * r2) * (1.0 / 24.0 + r * (1.0 / 120.0)));
    let y = hi + (lo + hi * p);
    // 2^e with |e| ≤ 1010: a normal number, so the product is exact scaling.
    y * f64::from_bits(((1023 + (k >> 7)) as u64) << 52)
}

/// e^x, below 0.52 ulp; the `libm` crate's (musl's) outside |x| ≤ 700 (where the result would
/// be near the ends of the double range) and for NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if x.abs() <= 700.0 {
        exp_inline(x)
    } else {
        exp_far(x)
    }
}

/// The rare path of [`exp`]: |x| > 700 and NaN, out of line.
#[cold]
#[inline(never)]
fn exp_far(x: f64) -> f64 {
    libm::exp(x)
}

/// [`exp`] of every lane, bit for bit, with one range check for all: the lanes' arithmetic is
/// independent, so the compiler runs them side by side (the FNN's 2p Gaussians of one input).
#[inline(always)]
pub fn exp_lanes<const N: usize>(x: [f64; N]) -> [f64; N] {
    let mut inline = true;
    for v in x {
        inline &= v.abs() <= 700.0;
    }
    // Loops rather than `map`, which the compiler leaves as a call.
    let mut out = [0.0; N];
    if inline {
        for (o, v) in out.iter_mut().zip(x) {
            *o = exp_inline(v);
        }
    } else {
        for (o, v) in out.iter_mut().zip(x) {
            *o = exp(v);
        }
    }
    out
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

    fn bits((s, c): (f64, f64)) -> (u64, u64) {
        (s.to_bits(), c.to_bits())
    }

    /// Beyond the reduction (|x| ≥ 2²⁰·π/2) and off the finite line, `sin_cos` is
    /// `f64::sin_cos`, whatever that computes; `sin_cos_kept` is `sin_cos` everywhere. Both are
    /// properties of this file's routing, not of the platform's libm (whose results are never
    /// compared with a bound here: accuracy is checked against musl's, bit for bit, above).
    #[test]
    fn beyond_the_reduction_it_is_std_and_kept_is_the_same_function() {
        let limit = f64::from_bits(u64::from(HIGH_WORD_LIMIT) << 32);
        for x in [limit, -limit, limit.next_up(), 1.7e6, -1e9, 1e300, f64::MAX] {
            assert_eq!(bits(sin_cos(x)), bits(x.sin_cos()), "{x:e}");
        }
        let mut rng = Rng(42);
        let spans = [3.0, 100.0, 1e7];
        for i in 0..300_000 {
            let x = (2.0 * rng.unit() - 1.0) * spans[i % 3];
            assert_eq!(bits(sin_cos(x)), bits(sin_cos_kept(x)), "{x:e}");
        }
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0] {
            assert_eq!(bits(sin_cos(v)), bits(sin_cos_kept(v)), "{v}");
        }
    }

    #[test]
    fn exp_within_one_ulp_of_msun() {
        let mut rng = Rng(7);
        let n = 600_000;
        let mut vs_msun = 0u32;
        for i in 0..n {
            // The FNN's arguments (−u², mostly in [−50, 0]), then the whole inline range.
            let x = match i % 3 {
                0 => -50.0 * rng.unit(),
                1 => -rng.unit() * rng.unit() * 4.0,
                _ => (2.0 * rng.unit() - 1.0) * 700.0,
            };
            let e = exp(x);
            let m = libm::exp(x);
            assert!(ulps(e, m) <= 1, "exp({x:e}) = {e:e}: msun {m:e}");
            vs_msun += u32::from(e != m);
        }
        // The `libm` crate's exp is FreeBSD msun's (below 1 ulp), so the last bit differs from it
        // in about a tenth of the arguments.
        assert!(vs_msun < n / 5, "{vs_msun} of {n} differ from msun's");
    }

    #[test]
    fn exp_is_exact_where_it_must_be_and_falls_back_outside_its_range() {
        assert_eq!(exp(0.0).to_bits(), 1.0f64.to_bits());
        assert_eq!(exp(-0.0).to_bits(), 1.0f64.to_bits());
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
        // The ends of the inline range, against msun's.
        for x in [700.0f64, -700.0, 699.9, -699.9] {
            let (e, m) = (exp(x), libm::exp(x));
            assert!(ulps(e, m) <= 1, "exp({x}) = {e:e}, msun {m:e}");
        }
        // Outside it, `f64::exp` itself.
        for x in [
            700.0f64.next_up(),
            (-700.0f64).next_down(),
            -745.0,
            709.7,
            1e3,
        ] {
            assert_eq!(exp(x).to_bits(), x.exp().to_bits(), "exp({x})");
        }
    }

    #[test]
    fn exp_lanes_is_exp_lane_by_lane() {
        let mut rng = Rng(11);
        for _ in 0..50_000 {
            let lanes = [
                -30.0 * rng.unit(),
                -rng.unit(),
                (2.0 * rng.unit() - 1.0) * 700.0,
                if rng.unit() < 0.01 {
                    -800.0
                } else {
                    -2.0 * rng.unit()
                },
            ];
            let got = exp_lanes(lanes);
            for (g, x) in got.iter().zip(lanes) {
                assert_eq!(g.to_bits(), exp(x).to_bits(), "lane {x:e}");
            }
        }
    }
}
