//! Lane-steps per second of the default study's drivetrain on the CPU, in f64 and f32, and the
//! floating-point operations one lane-step costs (counted exactly with an instrumented float).
//!
//! Run with `cargo bench --bench lanes`. The lanes are the default study's DT1 (13 DOFs) and DT2
//! (16 DOFs) cases at rated wind with the LC1 ripple, 64 lanes per batch, 4000 steps (0.2 s), and
//! DT1 of scenarios/nrel5mw-bending.toml with only its high-speed stage bending-torsional (19
//! DOFs) and as shipped (35 DOFs: every stage bending-torsional), which measure what the
//! translational DOFs cost.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use drivelanes::pipeline::{gather_lanes, lane_setup, prepare, LaneSetup, Prepared, VariantModel};
use drivelanes::program::real::Real;
use drivelanes::solve::{cpu, ChunkPartial, Lanes, Plan, Precision, Sink};
use std::cell::Cell;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};
use std::time::Duration;

struct Discard;
impl Sink for Discard {
    fn absorb(&self, _: usize, p: &ChunkPartial) {
        std::hint::black_box(p.mean.first());
    }
}

const LANES: usize = 64;
const STEPS: u64 = 4000;

fn setup(scenario: Option<&str>, variant: &str) -> (Prepared, usize, Vec<LaneSetup>) {
    let prep = prepare(
        scenario,
        &[],
        Some(&format!("variant={variant},design=LC1,wind_speed_mps=11.4")),
        None,
    )
    .expect("the default study is valid");
    let vi = prep
        .variants
        .iter()
        .position(|v| v.name == variant)
        .unwrap();
    let case = prep.cases.get(0);
    let setups: Vec<LaneSetup> = (0..LANES)
        .map(|_| lane_setup(&prep, &prep.variants[vi], &case).unwrap())
        .collect();
    (prep, vi, setups)
}

fn plan(prep: &Prepared) -> Plan {
    Plan {
        steps: STEPS,
        chunk_steps: 2000,
        stats_from_step: 0,
        ..prep.plan.clone()
    }
}

/// The batch's lanes as the backends take them.
fn with_lanes(prep: &Prepared, setups: &[LaneSetup], run: impl FnOnce(&Lanes)) {
    let (inputs, psi, wind) = gather_lanes(setups);
    let series = vec![false; setups.len()];
    run(&Lanes {
        inputs: &inputs,
        initial_psi: &psi,
        excitation: &wind,
        wind_samples: prep.wind_samples,
        excitation_channels: drivelanes::program::TORQUE_EXCITATION_CHANNELS,
        series: &series,
    });
}

/// The batch as a run computes it: the CPU's widest instruction set and its block width.
fn run(v: &VariantModel, prep: &Prepared, setups: &[LaneSetup], p: &Plan, precision: Precision) {
    with_lanes(prep, setups, |lanes| {
        cpu::run_batch(&v.model.program, lanes, p, precision, &Discard)
    });
}

fn throughput(c: &mut Criterion) {
    let bending = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/nrel5mw-bending.toml"
    );
    let hss_only = hss_only_bending(bending);
    for (label, scenario, variant) in [
        ("DT1", None, "DT1"),
        ("DT2", None, "DT2"),
        ("DT1_bending_hss", Some(hss_only.to_str().unwrap()), "DT1"),
        ("DT1_bending", Some(bending), "DT1"),
    ] {
        let (prep, vi, setups) = setup(scenario, variant);
        let v = &prep.variants[vi];
        let p = plan(&prep);
        let mut g = c.benchmark_group(format!("cpu_{label}"));
        g.throughput(Throughput::Elements(LANES as u64 * STEPS));
        g.sample_size(10)
            .measurement_time(Duration::from_secs(8))
            .warm_up_time(Duration::from_secs(1));
        for precision in [Precision::F64, Precision::F32] {
            g.bench_function(precision.name(), |b| {
                b.iter(|| run(v, &prep, &setups, &p, precision))
            });
        }
        g.finish();
        let flops = count_flops(v, &prep, &setups[..8]);
        println!("cpu_{label}: {flops:.0} floating-point operations per lane-step (RK4 step with its reductions)");
    }
}

/// nrel5mw-bending with its planetary stages torsional again (19 DOFs: only the high-speed
/// stage translates), written beside a copy of its data in the temporary folder.
fn hss_only_bending(bending: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(bending).unwrap();
    let mut kept = vec![];
    let mut skipping = false;
    let lines: Vec<&str> = text.lines().collect();
    for (i, line) in lines.iter().enumerate() {
        let planetary = *line == "[drivetrain.stages.bending]"
            && lines
                .get(i + 1)
                .is_some_and(|l| l.starts_with("sun_mass_kg"));
        if planetary {
            skipping = true;
        }
        if skipping && line.trim().is_empty() {
            skipping = false;
        }
        if !skipping {
            kept.push(*line);
        }
    }
    let dir = std::env::temp_dir().join(format!("drivelanes-bench-hss-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("data")).unwrap();
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/data/Cp_Ct_Cq.NREL5MW.txt"
        ),
        dir.join("data/Cp_Ct_Cq.NREL5MW.txt"),
    )
    .unwrap();
    let path = dir.join("nrel5mw-bending-hss.toml");
    std::fs::write(&path, kept.join("\n") + "\n").unwrap();
    path
}

thread_local! { static OPS: Cell<u64> = const { Cell::new(0) }; }

/// An f64 that counts every arithmetic operation, comparison and conversion-free math call.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
struct Counted(f64);

fn tick(n: u64) {
    OPS.with(|c| c.set(c.get() + n));
}

macro_rules! op {
    ($tr:ident, $f:ident, $o:tt) => {
        impl $tr for Counted {
            type Output = Counted;
            fn $f(self, r: Counted) -> Counted { tick(1); Counted(self.0 $o r.0) }
        }
    };
}
op!(Add, add, +);
op!(Sub, sub, -);
op!(Mul, mul, *);
op!(Div, div, /);
impl Neg for Counted {
    type Output = Counted;
    fn neg(self) -> Counted {
        Counted(-self.0)
    }
}
impl AddAssign for Counted {
    fn add_assign(&mut self, r: Counted) {
        *self = *self + r;
    }
}
impl SubAssign for Counted {
    fn sub_assign(&mut self, r: Counted) {
        *self = *self - r;
    }
}
impl MulAssign for Counted {
    fn mul_assign(&mut self, r: Counted) {
        *self = *self * r;
    }
}
impl Real for Counted {
    const NAME: &'static str = "counted";
    type Count = u64;
    fn count(c: bool) -> u64 {
        c as u64
    }
    fn from_f64(x: f64) -> Self {
        Counted(x)
    }
    fn to_f64(self) -> f64 {
        self.0
    }
    fn floor(self) -> Self {
        tick(1);
        Counted(self.0.floor())
    }
    fn exp(self) -> Self {
        tick(1);
        Counted(self.0.exp())
    }
    fn ln(self) -> Self {
        tick(1);
        Counted(self.0.ln())
    }
    fn abs(self) -> Self {
        tick(1);
        Counted(self.0.abs())
    }
    fn sqrt(self) -> Self {
        tick(1);
        Counted(self.0.sqrt())
    }
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
    fn max(self, o: Self) -> Self {
        tick(1);
        if self.0 > o.0 {
            self
        } else {
            o
        }
    }
    fn min(self, o: Self) -> Self {
        tick(1);
        if self.0 < o.0 {
            self
        } else {
            o
        }
    }
}

fn count_flops(v: &VariantModel, prep: &Prepared, setups: &[LaneSetup]) -> f64 {
    let steps = 400;
    let p = Plan {
        steps,
        chunk_steps: 400,
        stats_from_step: 0,
        ..prep.plan.clone()
    };
    OPS.with(|c| c.set(0));
    with_lanes(prep, setups, |lanes| {
        cpu::run_width::<Counted, 8>(&v.model.program, lanes, &p, &Discard)
    });
    OPS.with(|c| c.get()) as f64 / (steps as f64 * setups.len() as f64)
}

criterion_group!(benches, throughput);
criterion_main!(benches);
