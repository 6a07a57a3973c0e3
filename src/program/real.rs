//! The floating-point type a backend integrates in. The laws of the program are written once,
//! generic over it, so that f64 and f32 lanes follow the same arithmetic.

use std::fmt::Debug;
use std::ops::{
    Add, AddAssign, BitAnd, BitOr, BitOrAssign, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign,
};

pub trait Real:
    Copy
    + Send
    + Sync
    + Debug
    + Default
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + 'static
{
    const NAME: &'static str;
    /// An unsigned integer as wide as the type: per-lane counts and flags kept beside a block's
    /// values, so that a test of every lane compiles to vector compares of the same width (a
    /// `bool` per lane packs each mask down to bytes first).
    type Count: Copy
        + Send
        + Sync
        + Debug
        + Default
        + Eq
        + Add<Output = Self::Count>
        + AddAssign
        + BitAnd<Output = Self::Count>
        + BitOr<Output = Self::Count>
        + BitOrAssign
        + Not<Output = Self::Count>
        + Into<u64>
        + 'static;
    /// 1 where `c` holds, else 0.
    fn count(c: bool) -> Self::Count;
    fn from_f64(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn floor(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn is_finite(self) -> bool;
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    #[inline(always)]
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    #[inline(always)]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
}

macro_rules! impl_real {
    ($t:ty, $count:ty, $name:literal) => {
        impl Real for $t {
            const NAME: &'static str = $name;
            type Count = $count;
            #[inline(always)]
            fn count(c: bool) -> $count {
                c as $count
            }
            #[inline(always)]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn floor(self) -> Self {
                <$t>::floor(self)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            // Written as selects, not libm calls, so that loops over lanes vectorise and NaN
            // behaviour is the same in every backend.
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                if self > o {
                    self
                } else {
                    o
                }
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                if self < o {
                    self
                } else {
                    o
                }
            }
        }
    };
}
impl_real!(f64, u64, "f64");
impl_real!(f32, u32, "f32");
