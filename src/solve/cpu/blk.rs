//! Blocks of lanes: `Blk<R, N>`, one value per lane, with the lane arithmetic the laws are
//! written in (`program::lane::Lane`) as loops over the block's lanes that the compiler
//! vectorises; and the block width the running CPU's vector unit asks for.

// Index loops over lanes are the point here: they are the vector lanes of a block.
#![allow(clippy::needless_range_loop)]

use super::super::Precision;
use crate::program::lane::{Lane, Mask};
use crate::program::real::Real;
use std::ops::{Add, BitAnd, BitOr, Div, Index, IndexMut, Mul, Neg, Not, Sub};

/// The instruction set a block runs with: the widest the running CPU has among those the
/// kernel is compiled for (detected at run time, like the rest of the dispatch).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// The target's baseline (SSE2 on x86-64): 16-byte vectors.
    Portable,
    Avx2,
    Avx512,
}

impl Isa {
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }

    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512f",
        }
    }

    fn vector_bytes(self) -> usize {
        match self {
            Isa::Portable => 16,
            Isa::Avx2 => 32,
            Isa::Avx512 => 64,
        }
    }
}

/// Lanes per AVX2 block in both precisions (`block_width`).
pub(super) const AVX2_LANES: usize = 16;

/// Lanes per block for a precision on the running CPU. A block's per-operation overhead (loads
/// of constants and indices, the walk over a program's elements, the lane-by-lane scatter of the
/// LDDs) is shared by its lanes, and on AVX2 sixteen lanes measured best in both precisions: four
/// registers of f64 (2.63e6 lane-steps/s against 2.12e6 for two and 2.24e6 for eight) and two of
/// f32 (3.9e6 against 3.8e6 for four; docs/benchmarks.md). AVX-512 (not measured yet) keeps two
/// registers, 16 f64 or 32 f32; the baseline (SSE2), 4 or 8. A lane's arithmetic does not depend
/// on the width: results are bit-identical whatever it is (tests/cpu_blocks.rs).
pub fn block_width(precision: Precision) -> usize {
    match (Isa::detect(), precision) {
        (Isa::Avx2, _) => AVX2_LANES,
        (isa, Precision::F64) => 2 * isa.vector_bytes() / 8,
        (isa, Precision::F32) => 2 * isa.vector_bytes() / 4,
    }
}

/// One value per lane of a block. Working on whole blocks by value, rather than through
/// references, lets the compiler see that nothing aliases, so every operation vectorises.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Blk<R, const N: usize>(pub [R; N]);

/// One condition per lane of a block.
#[derive(Clone, Copy, Debug)]
pub struct BlkMask<const N: usize>(pub [bool; N]);

#[inline(always)]
pub(super) fn splat<R: Real, const N: usize>(x: R) -> Blk<R, N> {
    Blk([x; N])
}

impl<R, const N: usize> Index<usize> for Blk<R, N> {
    type Output = R;
    #[inline(always)]
    fn index(&self, l: usize) -> &R {
        &self.0[l]
    }
}
impl<R, const N: usize> IndexMut<usize> for Blk<R, N> {
    #[inline(always)]
    fn index_mut(&mut self, l: usize) -> &mut R {
        &mut self.0[l]
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $o:tt) => {
        impl<R: Real, const N: usize> $tr for Blk<R, N> {
            type Output = Blk<R, N>;
            #[inline(always)]
            fn $f(self, r: Blk<R, N>) -> Blk<R, N> {
                let mut o = self;
                for l in 0..N {
                    o.0[l] = self.0[l] $o r.0[l];
                }
                o
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<R: Real, const N: usize> Neg for Blk<R, N> {
    type Output = Blk<R, N>;
    #[inline(always)]
    fn neg(self) -> Blk<R, N> {
        Blk(self.0.map(|x| -x))
    }
}

macro_rules! mask_op {
    ($tr:ident, $f:ident, $o:tt) => {
        impl<const N: usize> $tr for BlkMask<N> {
            type Output = BlkMask<N>;
            #[inline(always)]
            fn $f(self, r: BlkMask<N>) -> BlkMask<N> {
                let mut o = self;
                for l in 0..N {
                    o.0[l] = self.0[l] $o r.0[l];
                }
                o
            }
        }
    };
}
mask_op!(BitAnd, bitand, &);
mask_op!(BitOr, bitor, |);
impl<const N: usize> Not for BlkMask<N> {
    type Output = BlkMask<N>;
    #[inline(always)]
    fn not(self) -> BlkMask<N> {
        BlkMask(self.0.map(|m| !m))
    }
}
impl<const N: usize> Mask for BlkMask<N> {}

#[inline(always)]
fn map1<R: Real, const N: usize>(a: Blk<R, N>, f: impl Fn(R) -> R) -> Blk<R, N> {
    let mut o = a;
    for l in 0..N {
        o.0[l] = f(a.0[l]);
    }
    o
}

#[inline(always)]
fn compare<R: Real, const N: usize>(
    a: Blk<R, N>,
    b: Blk<R, N>,
    f: impl Fn(R, R) -> bool,
) -> BlkMask<N> {
    let mut o = [false; N];
    for l in 0..N {
        o[l] = f(a.0[l], b.0[l]);
    }
    BlkMask(o)
}

/// The Cq cells a block's lanes were in at the last gather, and their corners. The rotor's
/// tip-speed ratio moves by about 1e-8 per step and the pitch only at controller samples, so the
/// lanes stay in their cells for hundreds of steps: the gather, lane by lane, is then skipped.
#[derive(Clone)]
pub struct CellCache<R, const N: usize> {
    row: Blk<R, N>,
    col: Blk<R, N>,
    corners: [Blk<R, N>; 4],
}

impl<R: Real, const N: usize> Default for CellCache<R, N> {
    fn default() -> Self {
        // No cell has a negative index: the first lookup gathers.
        let none = splat(R::from_f64(-1.0));
        CellCache {
            row: none,
            col: none,
            corners: [none; 4],
        }
    }
}

impl<R: Real, const N: usize> Lane for Blk<R, N> {
    type Mask = BlkMask<N>;
    type Scalar = R;
    type Table = [R];
    type CellCache = CellCache<R, N>;
    #[inline(always)]
    fn constant(x: f64) -> R {
        R::from_f64(x)
    }
    #[inline(always)]
    fn splat(s: R) -> Self {
        splat(s)
    }
    fn table(values: &[f64]) -> Box<[R]> {
        values.iter().map(|&v| R::from_f64(v)).collect()
    }
    #[inline(always)]
    fn floor(self) -> Self {
        map1(self, Real::floor)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        map1(self, Real::abs)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        map1(self, Real::sqrt)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        map1(self, Real::exp)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        map1(self, Real::ln)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let mut r = self;
        for l in 0..N {
            r.0[l] = Real::max(self.0[l], o.0[l]);
        }
        r
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        let mut r = self;
        for l in 0..N {
            r.0[l] = Real::min(self.0[l], o.0[l]);
        }
        r
    }
    #[inline(always)]
    fn gt(self, o: Self) -> BlkMask<N> {
        compare(self, o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> BlkMask<N> {
        compare(self, o, |a, b| a >= b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> BlkMask<N> {
        compare(self, o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> BlkMask<N> {
        compare(self, o, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> BlkMask<N> {
        compare(self, o, |a, b| a == b)
    }
    #[inline(always)]
    fn ne(self, o: Self) -> BlkMask<N> {
        compare(self, o, |a, b| a != b)
    }
    #[inline(always)]
    fn finite(self) -> BlkMask<N> {
        BlkMask(self.0.map(Real::is_finite))
    }
    #[inline(always)]
    fn select(m: BlkMask<N>, if_true: Self, if_false: Self) -> Self {
        let mut r = if_false;
        for l in 0..N {
            r.0[l] = if m.0[l] { if_true.0[l] } else { if_false.0[l] };
        }
        r
    }
    #[inline(always)]
    fn gather(table: &[R], row: Self, col: Self, cols: usize, at: (usize, usize)) -> Self {
        // The Cq lookup gathers from the table, lane by lane.
        let mut r = row;
        for l in 0..N {
            r.0[l] = <R as Lane>::gather(table, row.0[l], col.0[l], cols, at);
        }
        r
    }
    #[inline(always)]
    fn gather_cell(table: &[R], row: Self, col: Self, cols: usize) -> [Self; 4] {
        // One index per lane for the cell's four corners: the conversions to an index, not the
        // loads, were the lookup's cost.
        let mut c = [row; 4];
        for l in 0..N {
            let [c00, c01, c10, c11] = <R as Lane>::gather_cell(table, row.0[l], col.0[l], cols);
            (c[0].0[l], c[1].0[l], c[2].0[l], c[3].0[l]) = (c00, c01, c10, c11);
        }
        c
    }
    #[inline(always)]
    fn gather_cell_cached(
        table: &[R],
        row: Self,
        col: Self,
        cols: usize,
        cache: &mut CellCache<R, N>,
    ) -> [Self; 4] {
        // One branch-free test of the whole block; cell indices are whole numbers, so equality
        // is exact.
        let mut moved = false;
        for l in 0..N {
            moved |= (row.0[l] != cache.row.0[l]) | (col.0[l] != cache.col.0[l]);
        }
        if moved {
            cache.corners = Self::gather_cell(table, row, col, cols);
            cache.row = row;
            cache.col = col;
        }
        cache.corners
    }
}
