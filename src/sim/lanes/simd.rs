//! The lane type of the lane engine ([`Lane`]: L doubles stepped by one instruction each) and
//! the run-time choice of L. The one module of the lane engine that names CPU features.
//!
//! [`Lane`] is implemented for `f64` (L = 1, the lane engine's own scalar form, for tests) and
//! for `wide`'s `f64x2` and `f64x4`. Every operation is the IEEE operation of the scalar code
//! (no fused multiply–add anywhere: `wide` has one only as `mul_add`, which is never called),
//! so every lane gives the bits a scalar run gives.
//!
//! `wide` picks its instructions when armlab is compiled (SSE2 on a baseline x86-64 build: an
//! `f64x4` is two `f64x2` halves). [`dispatch`] calls the L = 4 engine inside a function
//! compiled with AVX2 enabled when the CPU has it (detected at run time), where the compiler
//! may use 256-bit and VEX-encoded instructions for the inlined lane code; elsewhere L = 2.

use std::ops::{Add, Div, Mul, Neg, Sub};

use wide::{f64x2, f64x4, u64x2, u64x4};

/// L doubles, operated on lane by lane. A mask is a `Self` whose lanes are all ones (true) or
/// all zeros (false).
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Send
    + Sync
    + 'static
{
    /// Lanes.
    const L: usize;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Lane i from `a[i]` (a.len() ≥ L).
    fn load(a: &[f64]) -> Self;
    /// Lane i into `out[i]` (out.len() ≥ L).
    fn store(self, out: &mut [f64]);
    /// Lane-wise a > b.
    fn gt(self, b: Self) -> Self;
    /// Lane-wise a < b.
    fn lt(self, b: Self) -> Self;
    /// Lane-wise a == b.
    fn eq(self, b: Self) -> Self;
    /// Lane-wise a >= b.
    fn ge(self, b: Self) -> Self;
    /// 2^(e − 1023) for the biased exponent e of each lane (sign and mantissa cleared).
    fn exp_floor(self) -> Self;
    /// From z = 1.5·2⁵² + n (n an integer, |n| < 2⁵¹), the masks of n odd and of bit 1 of n
    /// (the low bits of z's pattern are n mod 4).
    fn quadrant(z: Self) -> (Self, Self);
    /// Lane-wise `if self { a } else { b }` (`self` a mask).
    fn select(self, a: Self, b: Self) -> Self;
    /// True when every lane of the mask is set.
    fn all(self) -> bool;
    /// |x|, by clearing the sign bit.
    fn abs(self) -> Self;
    /// Lane i.
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        let mut a = [0.0; 4];
        self.store(&mut a);
        a[i]
    }
}

impl Lane for f64 {
    const L: usize = 1;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn load(a: &[f64]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn store(self, out: &mut [f64]) {
        out[0] = self;
    }
    #[inline(always)]
    fn gt(self, b: Self) -> Self {
        mask(self > b)
    }
    #[inline(always)]
    fn lt(self, b: Self) -> Self {
        mask(self < b)
    }
    #[inline(always)]
    fn eq(self, b: Self) -> Self {
        mask(self == b)
    }
    #[inline(always)]
    fn ge(self, b: Self) -> Self {
        mask(self >= b)
    }
    #[inline(always)]
    fn exp_floor(self) -> Self {
        f64::from_bits(self.to_bits() & EXP_BITS)
    }
    #[inline(always)]
    fn quadrant(z: Self) -> (Self, Self) {
        let n = z.to_bits();
        (
            f64::from_bits((n & 1).wrapping_neg()),
            f64::from_bits(((n >> 1) & 1).wrapping_neg()),
        )
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        if self.to_bits() != 0 { a } else { b }
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.to_bits() != 0
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

/// The exponent field of a double.
const EXP_BITS: u64 = 0x7ff0_0000_0000_0000;

#[inline(always)]
fn mask(b: bool) -> f64 {
    f64::from_bits(if b { u64::MAX } else { 0 })
}

macro_rules! wide_lane {
    ($t:ty, $u:ty, $n:literal) => {
        impl Lane for $t {
            const L: usize = $n;
            #[inline(always)]
            fn splat(v: f64) -> Self {
                <$t>::splat(v)
            }
            #[inline(always)]
            fn load(a: &[f64]) -> Self {
                let a: [f64; $n] = a[..$n].try_into().expect("L lanes");
                <$t>::new(a)
            }
            #[inline(always)]
            fn store(self, out: &mut [f64]) {
                out[..$n].copy_from_slice(&self.to_array());
            }
            #[inline(always)]
            fn gt(self, b: Self) -> Self {
                self.simd_gt(b)
            }
            #[inline(always)]
            fn lt(self, b: Self) -> Self {
                self.simd_lt(b)
            }
            #[inline(always)]
            fn eq(self, b: Self) -> Self {
                self.simd_eq(b)
            }
            #[inline(always)]
            fn ge(self, b: Self) -> Self {
                self.simd_ge(b)
            }
            #[inline(always)]
            fn exp_floor(self) -> Self {
                self & <$t>::splat(f64::from_bits(EXP_BITS))
            }
            #[inline(always)]
            fn quadrant(z: Self) -> (Self, Self) {
                let (n, one, zero) = (z.to_bits(), <$u>::splat(1), <$u>::splat(0));
                (
                    <$t>::from_bits(zero - (n & one)),
                    <$t>::from_bits(zero - ((n >> 1) & one)),
                )
            }
            #[inline(always)]
            fn select(self, a: Self, b: Self) -> Self {
                <$t>::select(self, a, b)
            }
            #[inline(always)]
            fn all(self) -> bool {
                <$t>::all(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
        }
    };
}

wide_lane!(f64x2, u64x2, 2);
wide_lane!(f64x4, u64x4, 4);

/// The widths the lane engine runs: 1 (its scalar form), 2 and 4.
pub const WIDTHS: [usize; 3] = [1, 2, 4];

/// The width for this CPU: 4 where AVX2 is detected at run time, else 2.
pub fn native_width() -> usize {
    if has_avx2() { 4 } else { 2 }
}

#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn has_avx2() -> bool {
    false
}

/// Something generic over the lane type, run by [`dispatch`].
pub trait LaneFn {
    /// What it returns.
    type Out;
    /// Runs it with lanes of type `V`.
    fn call<V: Lane>(self) -> Self::Out;
}

/// Runs `f` with `width` lanes (1, 2 or 4; anything else is taken as 2). Width 4 runs inside a
/// function compiled for AVX2 when the CPU has it, as plain `f64x4` code otherwise.
pub fn dispatch<F: LaneFn>(width: usize, f: F) -> F::Out {
    match width {
        1 => f.call::<f64>(),
        4 => four(f),
        _ => f.call::<f64x2>(),
    }
}

#[cfg(target_arch = "x86_64")]
fn four<F: LaneFn>(f: F) -> F::Out {
    if has_avx2() {
        #[allow(unsafe_code)]
        // SAFETY: the CPU was just seen to have AVX2, the one precondition of `four_avx2`.
        unsafe {
            four_avx2(f)
        }
    } else {
        f.call::<f64x4>()
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn four<F: LaneFn>(f: F) -> F::Out {
    f.call::<f64x4>()
}

/// The L = 4 engine with AVX2 (and AVX) enabled: FMA is not enabled, and Rust never contracts
/// a multiply and an add into one, so the arithmetic is the same IEEE operations.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx")]
#[allow(unsafe_code)]
unsafe fn four_avx2<F: LaneFn>(f: F) -> F::Out {
    f.call::<f64x4>()
}
