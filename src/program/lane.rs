//! The lane arithmetic the laws are written in. A law is a function generic over `Lane`: the CPU
//! backend runs it on blocks of lanes (`solve::cpu::Block`) and on single lanes (a `Real`), the
//! GPU backend on a tracing value (`solve::gpu::trace::Tr`) that records each operation and
//! prints it as WGSL. Laws use selects, never branches on a lane's values, so that every target
//! computes the same operations in the same order; only the program's structure (how many
//! meshes, which generator model) may decide what code exists.

use super::real::Real;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// A lane-wise condition.
pub trait Mask: Copy + BitAnd<Output = Self> + BitOr<Output = Self> + Not<Output = Self> {}

/// One value per lane, with the operations the laws use.
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Mask;
    /// A program constant held between uses: the f64 value rounded once to the lanes' precision.
    type Scalar: Copy + Send + Sync;
    /// A table the lanes gather from (the Cq surface).
    type Table: ?Sized + Send + Sync;
    /// What a target keeps of its last `gather_cell` to reuse while its lanes stay in the same
    /// cells (`gather_cell_cached`); `()` where it keeps nothing.
    type CellCache: Default + Clone + Send;
    fn constant(x: f64) -> Self::Scalar;
    /// Every lane the same constant.
    fn splat(s: Self::Scalar) -> Self;
    fn table(values: &[f64]) -> Box<Self::Table>;
    /// A constant used where it is written.
    #[inline(always)]
    fn lit(x: f64) -> Self {
        Self::splat(Self::constant(x))
    }
    fn floor(self) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    /// `self` where `self > o`, else `o`: the select, not libm's fmax, so that NaN goes the same
    /// way on every target.
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    fn ge(self, o: Self) -> Self::Mask;
    fn lt(self, o: Self) -> Self::Mask;
    fn le(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    fn ne(self, o: Self) -> Self::Mask;
    /// Neither NaN nor infinite.
    fn finite(self) -> Self::Mask;
    /// `if_true` where `m`, else `if_false`.
    fn select(m: Self::Mask, if_true: Self, if_false: Self) -> Self;
    /// `table[(row + at.0) cols + col + at.1]`, `row` and `col` whole numbers that keep the
    /// index within the table.
    fn gather(table: &Self::Table, row: Self, col: Self, cols: usize, at: (usize, usize)) -> Self;
    /// The four corners of the table's cell at (`row`, `col`): `[c00, c01, c10, c11]`, the
    /// values `gather` gives at `at` = (0, 0), (0, 1), (1, 0) and (1, 1). A target that loads
    /// them from one index computed once overrides this; the values are the same.
    #[inline(always)]
    fn gather_cell(table: &Self::Table, row: Self, col: Self, cols: usize) -> [Self; 4] {
        [(0, 0), (0, 1), (1, 0), (1, 1)].map(|at| Self::gather(table, row, col, cols, at))
    }
    /// `gather_cell`, for a target that may hand back the corners it gathered last when every
    /// lane's cell is the one it gathered them for: the same values, so the same bits.
    #[inline(always)]
    fn gather_cell_cached(
        table: &Self::Table,
        row: Self,
        col: Self,
        cols: usize,
        _cache: &mut Self::CellCache,
    ) -> [Self; 4] {
        Self::gather_cell(table, row, col, cols)
    }

    #[inline(always)]
    fn zero() -> Self {
        Self::lit(0.0)
    }
    #[inline(always)]
    fn one() -> Self {
        Self::lit(1.0)
    }
    #[inline(always)]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
}

/// The sum of `terms` in their order, started from the first rather than from zero: IEEE
/// arithmetic cannot drop an addition of zero (0 + -0 is +0), so a zero start would cost one
/// addition per sum on every target. Zero for no terms.
#[inline(always)]
pub fn sum_from_first<L: Lane, T: Copy>(terms: &[T], term: impl Fn(T) -> L) -> L {
    match terms.split_first() {
        None => L::zero(),
        Some((&first, rest)) => rest.iter().fold(term(first), |acc, &t| acc + term(t)),
    }
}

/// Lanes that also count integer steps: the event windows are compared in steps, exactly, on
/// every target. Whole-step counts fit u32 (program::NEVER is u32::MAX).
pub trait Stepped: Lane {
    type Step: Copy + Add<Output = Self::Step> + Sub<Output = Self::Step>;
    fn step_lit(s: u32) -> Self::Step;
    fn step_ge(a: Self::Step, b: Self::Step) -> Self::Mask;
    fn step_lt(a: Self::Step, b: Self::Step) -> Self::Mask;
    fn step_ne(a: Self::Step, b: Self::Step) -> Self::Mask;
    fn step_max(a: Self::Step, b: Self::Step) -> Self::Step;
    /// The step count as a lane value (exact below 2^24 in f32).
    fn step_value(s: Self::Step) -> Self;
    /// `a - b` where `m`, else 0: a difference that would wrap below zero is never formed.
    fn step_since(m: Self::Mask, a: Self::Step, b: Self::Step) -> Self::Step;
    /// `a` where `m`, else `b`.
    fn step_select(m: Self::Mask, a: Self::Step, b: Self::Step) -> Self::Step;
}

impl Mask for bool {}

impl<R: Real> Lane for R {
    type Mask = bool;
    type Scalar = R;
    type Table = [R];
    type CellCache = ();
    #[inline(always)]
    fn constant(x: f64) -> R {
        R::from_f64(x)
    }
    #[inline(always)]
    fn splat(s: R) -> Self {
        s
    }
    fn table(values: &[f64]) -> Box<[R]> {
        values.iter().map(|&v| R::from_f64(v)).collect()
    }
    #[inline(always)]
    fn floor(self) -> Self {
        Real::floor(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Real::abs(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Real::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        Real::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        Real::ln(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Real::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Real::min(self, o)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn ne(self, o: Self) -> bool {
        self != o
    }
    #[inline(always)]
    fn finite(self) -> bool {
        Real::is_finite(self)
    }
    #[inline(always)]
    fn select(m: bool, if_true: Self, if_false: Self) -> Self {
        if m {
            if_true
        } else {
            if_false
        }
    }
    #[inline(always)]
    fn gather(table: &[R], row: Self, col: Self, cols: usize, at: (usize, usize)) -> Self {
        table[(row.to_f64() as usize + at.0) * cols + col.to_f64() as usize + at.1]
    }
    #[inline(always)]
    fn gather_cell(table: &[R], row: Self, col: Self, cols: usize) -> [Self; 4] {
        let at = row.to_f64() as usize * cols + col.to_f64() as usize;
        let cell = &table[at..at + cols + 2];
        [cell[0], cell[1], cell[cols], cell[cols + 1]]
    }
}

impl<R: Real> Stepped for R {
    type Step = u64;
    #[inline(always)]
    fn step_lit(s: u32) -> u64 {
        s as u64
    }
    #[inline(always)]
    fn step_ge(a: u64, b: u64) -> bool {
        a >= b
    }
    #[inline(always)]
    fn step_lt(a: u64, b: u64) -> bool {
        a < b
    }
    #[inline(always)]
    fn step_ne(a: u64, b: u64) -> bool {
        a != b
    }
    #[inline(always)]
    fn step_max(a: u64, b: u64) -> u64 {
        a.max(b)
    }
    #[inline(always)]
    fn step_value(s: u64) -> Self {
        R::from_f64(s as f64)
    }
    #[inline(always)]
    fn step_since(m: bool, a: u64, b: u64) -> u64 {
        if m {
            a - b
        } else {
            0
        }
    }
    #[inline(always)]
    fn step_select(m: bool, a: u64, b: u64) -> u64 {
        if m {
            a
        } else {
            b
        }
    }
}
