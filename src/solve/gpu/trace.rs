//! A lane value that records instead of computing: running a law (program::laws) on `Tr`
//! writes each of its operations, in order, as a WGSL `let`, so that the generated kernel is the
//! CPU kernel's arithmetic by construction. Constants print as literals of the lanes' precision
//! (the f64 value rounded once, printed so that it reads back exactly). The tape also counts the
//! floating-point operations (add, sub, mul, div, min, max, floor, abs, sqrt, exp), the way the
//! `lanes` benchmark counts them on the CPU.

use super::super::Precision;
use crate::program::lane::{Lane, Mask, Stepped};
use std::cell::RefCell;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

struct Tape {
    precision: Precision,
    /// How each node is written where it is used: a literal, a variable, or its `let`'s name.
    names: Vec<String>,
    lines: Vec<String>,
    ops: u64,
}

thread_local! {
    static TAPE: RefCell<Option<Tape>> = const { RefCell::new(None) };
}

fn with<T>(f: impl FnOnce(&mut Tape) -> T) -> T {
    TAPE.with(|t| f(t.borrow_mut().as_mut().expect("a trace is open")))
}

/// Opens a trace on this thread. Nodes of an earlier trace must not be used after this.
pub fn begin(precision: Precision) {
    TAPE.with(|t| {
        *t.borrow_mut() = Some(Tape {
            precision,
            names: Vec::new(),
            lines: Vec::new(),
            ops: 0,
        })
    });
}

/// The lines recorded since the last call, each indented by `indent`.
pub fn take_lines(indent: &str) -> String {
    with(|t| {
        let mut o = String::new();
        for l in t.lines.drain(..) {
            o.push_str(indent);
            o.push_str(&l);
            o.push('\n');
        }
        o
    })
}

/// Floating-point operations recorded since `begin`.
pub fn ops() -> u64 {
    with(|t| t.ops)
}

/// Closes the trace.
pub fn end() {
    TAPE.with(|t| *t.borrow_mut() = None);
}

/// A literal of the lanes' precision: `x` rounded once to the lane type, printed in Rust's
/// shortest round-trip form so that it reads back exactly.
pub fn literal(precision: Precision, x: f64) -> String {
    assert!(x.is_finite(), "the assembly writes finite constants");
    let s = match precision {
        Precision::F32 => format!("{:?}f", x as f32),
        Precision::F64 => format!("{x:?}lf"),
    };
    if s.starts_with('-') {
        format!("({s})")
    } else {
        s
    }
}

fn named(text: String) -> u32 {
    with(|t| {
        t.names.push(text);
        (t.names.len() - 1) as u32
    })
}

/// Records `let <prefix>N = expr;`; `counted` adds one floating-point operation.
fn emit(prefix: &str, expr: String, counted: bool) -> u32 {
    with(|t| {
        let id = t.names.len();
        let name = format!("{prefix}{id}");
        t.lines.push(format!("let {name} = {expr};"));
        t.names.push(name);
        if counted {
            t.ops += 1;
        }
        id as u32
    })
}

fn name(id: u32) -> String {
    with(|t| t.names[id as usize].clone())
}

/// A lane value of the trace.
#[derive(Clone, Copy, Debug)]
pub struct Tr(u32);

/// A lane-wise condition of the trace (a WGSL bool).
#[derive(Clone, Copy, Debug)]
pub struct TrMask(u32);

/// A whole-step count of the trace (a WGSL u32).
#[derive(Clone, Copy, Debug)]
pub struct TrStep(u32);

impl Tr {
    /// The kernel's variable `name`, read where the value is used.
    pub fn var(name: &str) -> Tr {
        Tr(named(name.to_string()))
    }
    /// How the value is written in WGSL.
    pub fn text(self) -> String {
        name(self.0)
    }
}

impl TrMask {
    pub fn text(self) -> String {
        name(self.0)
    }
}

impl TrStep {
    pub fn text(self) -> String {
        name(self.0)
    }
}

impl TrStep {
    pub fn var(name: &str) -> TrStep {
        TrStep(named(name.to_string()))
    }
}

macro_rules! binary {
    ($ty:ident, $tr:ident, $f:ident, $o:literal, $counted:expr, $prefix:literal) => {
        impl $tr for $ty {
            type Output = $ty;
            fn $f(self, r: $ty) -> $ty {
                $ty(emit(
                    $prefix,
                    format!("{} {} {}", name(self.0), $o, name(r.0)),
                    $counted,
                ))
            }
        }
    };
}
binary!(Tr, Add, add, "+", true, "lv");
binary!(Tr, Sub, sub, "-", true, "lv");
binary!(Tr, Mul, mul, "*", true, "lv");
binary!(Tr, Div, div, "/", true, "lv");
binary!(TrMask, BitAnd, bitand, "&", false, "lm");
binary!(TrMask, BitOr, bitor, "|", false, "lm");
binary!(TrStep, Add, add, "+", false, "ls");
binary!(TrStep, Sub, sub, "-", false, "ls");

impl Neg for Tr {
    type Output = Tr;
    fn neg(self) -> Tr {
        Tr(emit("lv", format!("-{}", name(self.0)), false))
    }
}

impl Not for TrMask {
    type Output = TrMask;
    fn not(self) -> TrMask {
        TrMask(emit("lm", format!("!{}", name(self.0)), false))
    }
}

impl Mask for TrMask {}

fn call(f: &str, a: Tr) -> Tr {
    Tr(emit("lv", format!("{f}({})", name(a.0)), true))
}

fn compare(a: Tr, o: &str, b: Tr) -> TrMask {
    TrMask(emit(
        "lm",
        format!("{} {o} {}", name(a.0), name(b.0)),
        false,
    ))
}

impl Lane for Tr {
    type Mask = TrMask;
    type Scalar = f64;
    type Table = ();
    type CellCache = ();
    fn constant(x: f64) -> f64 {
        x
    }
    fn splat(s: f64) -> Tr {
        let text = with(|t| literal(t.precision, s));
        Tr(named(text))
    }
    fn table(_: &[f64]) -> Box<()> {
        Box::new(())
    }
    fn floor(self) -> Tr {
        call("floor", self)
    }
    fn abs(self) -> Tr {
        call("abs", self)
    }
    fn sqrt(self) -> Tr {
        call("sqrt", self)
    }
    fn exp(self) -> Tr {
        // SHADER_F64 has no exp: it is evaluated in f32 whatever the lanes' precision.
        match with(|t| t.precision) {
            Precision::F32 => call("exp", self),
            Precision::F64 => Tr(emit("lv", format!("R(exp(f32({})))", name(self.0)), true)),
        }
    }
    fn ln(self) -> Tr {
        // As exp: SHADER_F64 has no log either.
        match with(|t| t.precision) {
            Precision::F32 => call("log", self),
            Precision::F64 => Tr(emit("lv", format!("R(log(f32({})))", name(self.0)), true)),
        }
    }
    // The template's maxr and minr are selects, as Real::max and Real::min are; WGSL leaves the
    // NaN behaviour of its max and min built-ins open.
    fn max(self, o: Tr) -> Tr {
        Tr(emit(
            "lv",
            format!("maxr({}, {})", name(self.0), name(o.0)),
            true,
        ))
    }
    fn min(self, o: Tr) -> Tr {
        Tr(emit(
            "lv",
            format!("minr({}, {})", name(self.0), name(o.0)),
            true,
        ))
    }
    fn gt(self, o: Tr) -> TrMask {
        compare(self, ">", o)
    }
    fn ge(self, o: Tr) -> TrMask {
        compare(self, ">=", o)
    }
    fn lt(self, o: Tr) -> TrMask {
        compare(self, "<", o)
    }
    fn le(self, o: Tr) -> TrMask {
        compare(self, "<=", o)
    }
    fn eq(self, o: Tr) -> TrMask {
        compare(self, "==", o)
    }
    fn ne(self, o: Tr) -> TrMask {
        compare(self, "!=", o)
    }
    // The template's is_finite tests the bits: WGSL has no isnan, and a compiler may fold
    // `x != x` away.
    fn finite(self) -> TrMask {
        TrMask(emit("lm", format!("is_finite({})", name(self.0)), false))
    }
    fn select(m: TrMask, if_true: Tr, if_false: Tr) -> Tr {
        Tr(emit(
            "lv",
            format!(
                "select({}, {}, {})",
                name(if_false.0),
                name(if_true.0),
                name(m.0)
            ),
            false,
        ))
    }
    fn gather(_: &(), row: Tr, col: Tr, cols: usize, at: (usize, usize)) -> Tr {
        Tr(emit(
            "lv",
            format!(
                "cq_table[(u32({}) + {}u) * {cols}u + u32({}) + {}u]",
                name(row.0),
                at.0,
                name(col.0),
                at.1
            ),
            false,
        ))
    }
}

impl Stepped for Tr {
    type Step = TrStep;
    fn step_lit(s: u32) -> TrStep {
        TrStep(named(format!("{s}u")))
    }
    fn step_ge(a: TrStep, b: TrStep) -> TrMask {
        TrMask(emit("lm", format!("{} >= {}", name(a.0), name(b.0)), false))
    }
    fn step_lt(a: TrStep, b: TrStep) -> TrMask {
        TrMask(emit("lm", format!("{} < {}", name(a.0), name(b.0)), false))
    }
    fn step_ne(a: TrStep, b: TrStep) -> TrMask {
        TrMask(emit("lm", format!("{} != {}", name(a.0), name(b.0)), false))
    }
    fn step_max(a: TrStep, b: TrStep) -> TrStep {
        TrStep(emit(
            "ls",
            format!("max({}, {})", name(a.0), name(b.0)),
            false,
        ))
    }
    fn step_value(s: TrStep) -> Tr {
        Tr(emit("lv", format!("R({})", name(s.0)), false))
    }
    fn step_since(m: TrMask, a: TrStep, b: TrStep) -> TrStep {
        TrStep(emit(
            "ls",
            format!("select(0u, {} - {}, {})", name(a.0), name(b.0), name(m.0)),
            false,
        ))
    }
    fn step_select(m: TrMask, a: TrStep, b: TrStep) -> TrStep {
        TrStep(emit(
            "ls",
            format!("select({}, {}, {})", name(b.0), name(a.0), name(m.0)),
            false,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The trace writes the law's operations in order, with literals of the lanes' precision,
    /// and counts the floating-point ones.
    #[test]
    fn records_operations_in_order() {
        begin(Precision::F32);
        let x = Tr::var("x0");
        let y = (x * Tr::lit(2.0) - Tr::lit(-0.5)).max(Tr::zero());
        let m = y.gt(Tr::lit(1.0));
        let z = Tr::select(m, y, -x);
        let text = take_lines("");
        assert_eq!(
            text,
            "let lv2 = x0 * 2.0f;\n\
             let lv4 = lv2 - (-0.5f);\n\
             let lv6 = maxr(lv4, 0.0f);\n\
             let lm8 = lv6 > 1.0f;\n\
             let lv9 = -x0;\n\
             let lv10 = select(lv9, lv6, lm8);\n"
        );
        assert_eq!(z.text(), "lv10");
        assert_eq!(ops(), 3);
        end();
    }
}
