//! Native benchmark of the two FMUs (`cargo xtask bench`, or
//! `cargo bench --bench native -- --plant LIB.so --controller LIB.so --out FILE.json`).
//!
//! Each case is measured on three drivers doing identical work (see `drivers`): the packaged
//! library through its C ABI (dlopen/dlsym, as an importer calls it), the safe runtime from Rust,
//! and the model alone (the floor). Before measuring, each side sets its instances up as a master
//! does and runs the closed loop for 0.2 s from the paper's x(0), so that the state is a closed
//! loop's and not a start value. Figures are medians over interleaved runs (`measure`), in ns per
//! call; the sides' outputs are compared bit for bit at the end of each case.
//!
//! With `--plant3` and `--controller3` (the libraries of the FMI 3.0 archives), each case that
//! FMI 3.0 can express (all but those with input derivatives) has a fourth side: the same calls
//! through the FMI 3.0 C ABI (`api3`), timed in the same rounds; its outputs must equal the FMI
//! 2.0 side's bit for bit (asserted after the timed calls).

mod api;
mod api3;
mod dl;
mod drivers;
mod master;
mod me;
mod measure;
#[path = "../../fmus/no_alloc.rs"]
#[allow(dead_code)] // the allocator and `allocations` are used; the logger helpers are not
mod no_alloc;
mod pyfmu;

/// Counts the heap allocations of the runtime and model drivers, which run in this binary (the
/// dlopen'ed libraries have their own allocator: their C ABI path is covered by the FMU crates'
/// `no_alloc` tests).
#[global_allocator]
static ALLOCATOR: no_alloc::Counting = no_alloc::Counting;

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use serde_json::{Value, json};
use sfjrm::fmi::ValueRef;
use sfjrm::models::controller::{self, SmcHgoController, vr as cvr};
use sfjrm::models::plant::{self, FlexibleJointPlant, vr as pvr};

use api::{Ffi, Library};
use api3::{Ffi3, Library3};
use drivers::{CONTROLLER_INPUTS, CONTROLLER_OUTPUTS, Config, Direct, Inst, Loop};
use drivers::{PLANT_INPUTS, PLANT_OUTPUTS};
use master::Fmu;
use pyfmu::{Mapped, PyPlant};

const WARM_UP_TIME: f64 = 0.2;
const ORDERS: [i32; 3] = [1, 2, 3];

#[derive(Clone, Copy, Debug)]
enum Unit {
    Plant,
    Controller,
    Both,
}

impl Unit {
    fn name(self) -> &'static str {
        match self {
            Unit::Plant => "FlexibleJointPlant",
            Unit::Controller => "SmcHgoController",
            Unit::Both => "both",
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    DoStep(f64),
    /// The controller's doStep with h from integer nanoseconds (`Loop::controller_step_ns`).
    DoStepNs(u64),
    /// One step of the master: every exchange of `Loop::step` and both doSteps.
    ClosedLoop(f64),
    GetReal(&'static [ValueRef]),
    SetReal(&'static [ValueRef]),
    /// The plant's derivatives of theta1, orders 1..3.
    OutputDerivatives,
    /// The controller's input derivatives of y, orders 1..3.
    InputDerivatives,
}

struct Case {
    group: &'static str,
    unit: Unit,
    label: String,
    op: Op,
    config: Config,
}

impl Case {
    fn h(&self) -> Option<f64> {
        match self.op {
            Op::DoStep(h) | Op::ClosedLoop(h) => Some(h),
            Op::DoStepNs(ns) => Some(ns as f64 * 1e-9),
            _ => None,
        }
    }

    /// Whether FMI 3.0 has the calls of the case: all but the input derivatives.
    fn fmi3(&self) -> bool {
        !self.config.derivatives && !matches!(self.op, Op::InputDerivatives)
    }

    /// The step of the warm-up closed loop.
    fn warm_up_step(&self) -> f64 {
        self.h().unwrap_or(1e-3)
    }
}

/// Runs the operation of a case `n` times on a loop. The match is outside the loops.
#[inline(always)]
fn run<P: Fmu, C: Fmu>(op: Op, unit: Unit, l: &mut Loop<P, C>, n: u64) {
    match (op, unit) {
        (Op::DoStep(h), Unit::Plant) => {
            for _ in 0..n {
                black_box(&mut *l).plant.do_step(h);
            }
        }
        (Op::DoStep(h), _) => {
            for _ in 0..n {
                black_box(&mut *l).controller_step(h);
            }
        }
        (Op::DoStepNs(ns), _) => {
            for _ in 0..n {
                black_box(&mut *l).controller_step_ns(ns);
            }
        }
        (Op::ClosedLoop(h), _) => {
            for _ in 0..n {
                black_box(&mut *l).step(h);
            }
        }
        (Op::GetReal(vrs), unit) => {
            let mut out = [0.0; 9];
            let out = &mut out[..vrs.len()];
            for _ in 0..n {
                let l = black_box(&mut *l);
                match unit {
                    Unit::Plant => l.plant.get_reals(vrs, out),
                    _ => l.ctrl.get_reals(vrs, out),
                }
                black_box(&*out);
            }
        }
        (Op::SetReal(vrs), unit) => {
            // The values of the last exchange: tau = u, tau_d = 0; y = theta1, xi = plant xi.
            let values = match unit {
                Unit::Plant => [l.c[0], 0.0, 0.0, 0.0, 0.0],
                _ => [l.p[0], l.p[4], l.p[5], l.p[6], l.p[7]],
            };
            let values = &values[..vrs.len()];
            for _ in 0..n {
                let l = black_box(&mut *l);
                match unit {
                    Unit::Plant => l.plant.set_reals(vrs, black_box(values)),
                    _ => l.ctrl.set_reals(vrs, black_box(values)),
                }
            }
        }
        (Op::OutputDerivatives, _) => {
            let mut out = [0.0; 3];
            for _ in 0..n {
                black_box(&mut *l)
                    .plant
                    .output_derivatives(&[pvr::theta1; 3], &ORDERS, &mut out);
                black_box(&out);
            }
        }
        (Op::InputDerivatives, _) => {
            let dy = l.dy;
            for _ in 0..n {
                black_box(&mut *l).ctrl.set_input_derivatives(
                    &[cvr::y; 3],
                    &ORDERS,
                    black_box(&dy),
                );
            }
        }
    }
}

/// The calls counted by callgrind (`--callgrind N`): nothing else runs inside.
#[inline(never)]
fn profiled<P: Fmu, C: Fmu>(op: Op, unit: Unit, l: &mut Loop<P, C>, n: u64) {
    run(op, unit, l, n);
}

fn fmt_h(h: f64) -> String {
    format!("{h:e}")
}

fn cases() -> Vec<Case> {
    let default = Config {
        output_feedback: true,
        eps: 0.01,
        order: 3,
        derivatives: false,
    };
    let steps = [1e-4, 1e-3, 1e-2];
    let mut cases = Vec::new();
    let mut add = |group, unit, label: String, op, config| {
        cases.push(Case {
            group,
            unit,
            label,
            op,
            config,
        })
    };
    // The controller's configurations, each named as its labels start.
    let mut controller = vec![(
        "SFC ".to_string(),
        Config {
            output_feedback: false,
            ..default
        },
    )];
    for eps in [0.01, 0.001] {
        for order in 0..=3 {
            let config = Config {
                eps,
                order,
                ..default
            };
            controller.push((format!("OFC eps={eps} order {order} "), config));
        }
        let config = Config {
            eps,
            derivatives: true,
            ..default
        };
        controller.push((format!("OFC eps={eps} input derivatives "), config));
    }
    // The plant's doSteps at each h, then the controller's, each h in all its configurations.
    let plant = vec![(String::new(), default)];
    for (unit, configurations) in [(Unit::Plant, plant), (Unit::Controller, controller)] {
        for h in steps {
            for (name, config) in &configurations {
                let label = format!("{name}h={}", fmt_h(h));
                add("doStep", unit, label, Op::DoStep(h), *config);
            }
        }
    }
    for eps in [0.01, 0.001] {
        let config = Config { eps, ..default };
        let label = format!("OFC eps={eps} order 3 h=1e-4 from integer ns");
        add(
            "doStep",
            Unit::Controller,
            label,
            Op::DoStepNs(100_000),
            config,
        );
    }
    let ofc = default;
    // The exchanges of one value and of all, in the output-feedback configuration.
    type Exchange = fn(&'static [ValueRef]) -> Op;
    let get_set: [(&str, &str, Exchange, _); 2] = [
        (
            "getReal",
            "output",
            Op::GetReal,
            [
                (Unit::Plant, &PLANT_OUTPUTS[..], "theta1"),
                (Unit::Controller, &CONTROLLER_OUTPUTS[..], "u"),
            ],
        ),
        (
            "setReal",
            "input",
            Op::SetReal,
            [
                (Unit::Plant, &PLANT_INPUTS[..], "tau"),
                (Unit::Controller, &CONTROLLER_INPUTS[..], "y"),
            ],
        ),
    ];
    for (group, noun, op, units) in get_set {
        for (unit, vrs, first) in units {
            let one = format!("1 {noun} ({first})");
            add(group, unit, one, op(&vrs[..1]), ofc);
            let all = format!("all {} {noun}s", vrs.len());
            add(group, unit, all, op(vrs), ofc);
        }
    }
    let derivatives = [
        (
            "getRealOutputDerivatives",
            Unit::Plant,
            "theta1",
            Op::OutputDerivatives,
        ),
        (
            "setRealInputDerivatives",
            Unit::Controller,
            "y",
            Op::InputDerivatives,
        ),
    ];
    for (group, unit, variable, op) in derivatives {
        add(group, unit, format!("{variable} orders 1..3"), op, ofc);
    }
    let closed = [
        ("OFC eps=0.01 order 3 h=1e-4", 1e-4, ofc),
        (
            "OFC eps=0.001 order 3 h=1e-3",
            1e-3,
            Config { eps: 0.001, ..ofc },
        ),
        (
            "OFC eps=0.01 input derivatives h=1e-4",
            1e-4,
            Config {
                derivatives: true,
                ..ofc
            },
        ),
        (
            "SFC h=1e-3",
            1e-3,
            Config {
                output_feedback: false,
                ..ofc
            },
        ),
    ];
    for (label, h, config) in closed {
        add(
            "closedLoop",
            Unit::Both,
            label.into(),
            Op::ClosedLoop(h),
            config,
        );
    }
    cases
}

/// A loop on any drivers, along the closed loop for `WARM_UP_TIME` at step `h`.
fn closed_loop<P: Fmu, C: Fmu>(plant: P, ctrl: C, config: Config, h: f64) -> Loop<P, C> {
    let mut l = Loop::new(plant, ctrl, config);
    let n = (WARM_UP_TIME / h).round() as u64;
    for _ in 0..n {
        l.step(h);
    }
    l
}

/// A loop on any drivers, warmed up along the closed loop.
fn warmed<P: Fmu, C: Fmu>(plant: P, ctrl: C, case: &Case) -> Loop<P, C> {
    let mut l = closed_loop(plant, ctrl, case.config, case.warm_up_step());
    // The derivatives the controller gets at this point (for the input-derivative cases).
    l.plant
        .output_derivatives(&[pvr::theta1; 3], &ORDERS, &mut l.dy);
    l
}

/// One case on its three drivers, warmed up and calibrated, with the samples so far.
struct Prepared {
    case: Case,
    ffi: Loop<Ffi, Ffi>,
    /// The same calls through the FMI 3.0 C ABI (side 3), when the case has them.
    ffi3: Option<Loop<Ffi3, Ffi3>>,
    inst: Loop<Inst<FlexibleJointPlant>, Inst<SmcHgoController>>,
    direct: Loop<Direct<FlexibleJointPlant>, Direct<SmcHgoController>>,
    tally: measure::Tally,
}

impl Prepared {
    fn new(
        case: Case,
        plant_lib: Library,
        ctrl_lib: Library,
        libs3: Option<(Library3, Library3)>,
        target: Duration,
    ) -> Self {
        let ffi = warmed(
            Ffi::new(plant_lib, "plant", plant::GUID),
            Ffi::new(ctrl_lib, "controller", controller::GUID),
            &case,
        );
        let ffi3 = libs3.filter(|_| case.fmi3()).map(|(plant3, ctrl3)| {
            warmed(
                Ffi3::new(plant3, "plant", plant::INFO.instantiation_token),
                Ffi3::new(ctrl3, "controller", controller::INFO.instantiation_token),
                &case,
            )
        });
        let inst = warmed(Inst::new("plant"), Inst::new("controller"), &case);
        let direct = warmed(Direct::new(), Direct::new(), &case);
        let mut p = Prepared {
            case,
            ffi,
            ffi3,
            inst,
            direct,
            tally: Default::default(),
        };
        p.tally.batch = measure::calibrate(&mut p, target);
        p.tally.counting = true;
        p
    }
}

impl measure::Sides for Prepared {
    fn sides(&self) -> usize {
        3 + usize::from(self.ffi3.is_some())
    }

    fn run(&mut self, side: usize, n: u64) {
        let (op, unit) = (self.case.op, self.case.unit);
        self.tally.run(side, n, || match side {
            0 => run(op, unit, &mut self.ffi, n),
            3 => run(op, unit, self.ffi3.as_mut().expect("an FMI 3.0 side"), n),
            1 => run(op, unit, &mut self.inst, n),
            _ => run(op, unit, &mut self.direct, n),
        });
    }
}

/// The PythonFMU plant's doStep (side 0) against our plant's (side 1), both through the C ABI,
/// each in a loop with our controller warmed up along the closed loop at the case's step; then
/// the plant alone is stepped with tau held, as in our plant's doStep cases.
struct PyPrepared {
    label: String,
    h: f64,
    py: Loop<Mapped, Ffi>,
    ours: Loop<Ffi, Ffi>,
    batch: u64,
    samples: [Vec<f64>; 2],
}

impl PyPrepared {
    fn new(py: &PyPlant, plant_lib: Library, ctrl_lib: Library, h: f64, target: Duration) -> Self {
        let config = Config {
            output_feedback: true,
            eps: 0.01,
            order: 3,
            derivatives: false,
        };
        let controller = || Ffi::new(ctrl_lib, "controller", controller::GUID);
        let mut p = PyPrepared {
            label: format!("h={}", fmt_h(h)),
            h,
            py: closed_loop(py.instantiate(), controller(), config, h),
            ours: closed_loop(
                Ffi::new(plant_lib, "plant", plant::GUID),
                controller(),
                config,
                h,
            ),
            batch: 0,
            samples: Default::default(),
        };
        p.batch = measure::calibrate(&mut p, target);
        p
    }

    /// The largest difference of the two plants' states (theta1, omega1, theta2, omega2, xi).
    fn max_difference(&mut self) -> f64 {
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        self.py.plant.get_reals(&PLANT_OUTPUTS[..8], &mut a);
        self.ours.plant.get_reals(&PLANT_OUTPUTS[..8], &mut b);
        a.iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }
}

impl measure::Sides for PyPrepared {
    fn sides(&self) -> usize {
        2
    }

    fn run(&mut self, side: usize, n: u64) {
        let op = Op::DoStep(self.h);
        match side {
            0 => run(op, Unit::Plant, &mut self.py, n),
            _ => run(op, Unit::Plant, &mut self.ours, n),
        }
    }
}

/// The PythonFMU's steps; its batches are this many times longer than the other cases' (a
/// batch of its calls is also one of ours, which are about 100x shorter).
const PY_STEPS: [f64; 2] = [1e-3, 1e-2];
const PY_BATCH_FACTOR: u32 = 10;
/// The largest state difference accepted between the two plants: same equations and RK4 substeps,
/// so they may differ by rounding only.
const PY_AGREEMENT: f64 = 1e-9;

/// The rounds of each case are spread over this many passes through all cases.
const PASSES: usize = 10;

struct Args {
    plant: PathBuf,
    controller: PathBuf,
    /// The libraries of the FMI 3.0 archives: the cases' FMI 3.0 sides.
    plant3: Option<PathBuf>,
    controller3: Option<PathBuf>,
    out: Option<PathBuf>,
    runs: usize,
    target: Duration,
    filter: Option<String>,
    only: Option<String>,
    callgrind: Option<u64>,
    /// `--callgrind-side model`: the model-exchange cases on the model alone instead of the C ABI.
    callgrind_model: bool,
    /// The extracted PythonFMU plant and the libpython it needs, or why there is none.
    pyfmu: Option<PathBuf>,
    libpython: Option<PathBuf>,
    pyfmu_skip: Option<String>,
}

fn usage() -> ! {
    eprintln!(
        "usage: native --plant LIB.so --controller LIB.so [--plant3 LIB.so --controller3 LIB.so] \
         [--out FILE.json] [--runs N] [--batch-ms MS] [--filter TEXT] [--only 'GROUP FMU CASE'] [--callgrind N [--callgrind-side ffi|model]]\n\
         [--pyfmu DIR --libpython LIB.so | --pyfmu-skip REASON]\n\
         --plant3/--controller3: the libraries of the FMI 3.0 archives, timed through fmi3* beside fmi2*\n\
         --pyfmu DIR: the PythonFMU plant's extracted .fmu, measured against ours (doStep)\n\
         --callgrind N: run N calls of each selected case through the C ABI only, inside\n\
         `profiled`, for valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*profiled*';\n\
         --callgrind-side model: the modelExchange cases on the model alone (the floor) instead\n\
         of through the C ABI"
    );
    std::process::exit(2)
}

fn parse_args() -> Args {
    let mut args = Args {
        plant: PathBuf::new(),
        controller: PathBuf::new(),
        plant3: None,
        controller3: None,
        out: None,
        runs: 30,
        target: Duration::from_millis(2),
        filter: None,
        only: None,
        callgrind: None,
        callgrind_model: false,
        pyfmu: None,
        libpython: None,
        pyfmu_skip: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        // `cargo bench` passes --bench to harness = false targets.
        if flag == "--bench" {
            continue;
        }
        let Some(value) = it.next() else {
            eprintln!("native: {flag} needs a value");
            usage()
        };
        let number = |v: &str| -> f64 {
            v.parse().unwrap_or_else(|_| {
                eprintln!("native: {flag}: not a number: {v}");
                usage()
            })
        };
        match flag.as_str() {
            "--plant" => args.plant = value.into(),
            "--controller" => args.controller = value.into(),
            "--plant3" => args.plant3 = Some(value.into()),
            "--controller3" => args.controller3 = Some(value.into()),
            "--out" => args.out = Some(value.into()),
            "--runs" => args.runs = (number(&value) as usize).max(1),
            "--batch-ms" => args.target = Duration::from_secs_f64(number(&value).max(0.01) / 1e3),
            "--filter" => args.filter = Some(value),
            "--only" => args.only = Some(value),
            "--callgrind" => args.callgrind = Some(number(&value) as u64),
            "--callgrind-side" => match value.as_str() {
                "ffi" => args.callgrind_model = false,
                "model" => args.callgrind_model = true,
                _ => {
                    eprintln!("native: --callgrind-side is ffi or model, not {value}");
                    usage()
                }
            },
            "--pyfmu" => args.pyfmu = Some(value.into()),
            "--libpython" => args.libpython = Some(value.into()),
            "--pyfmu-skip" => args.pyfmu_skip = Some(value),
            _ => {
                eprintln!("native: unknown argument {flag}");
                usage()
            }
        }
    }
    if args.plant.as_os_str().is_empty()
        || args.controller.as_os_str().is_empty()
        || args.plant3.is_some() != args.controller3.is_some()
    {
        usage()
    }
    args
}

fn machine() -> Value {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into());
    let rustc = std::process::Command::new(std::env::var("RUSTC").unwrap_or("rustc".into()))
        .arg("-V")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let load = std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default();
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    json!({"cpu": cpu, "rustc": rustc, "profile": "release", "cores": cores, "loadavg_at_start": load})
}

/// The PythonFMU plant from `--pyfmu` and `--libpython`, else why it is not measured.
fn python_plant(args: &Args) -> Result<PyPlant, String> {
    if let Some(why) = &args.pyfmu_skip {
        return Err(why.clone());
    }
    match (&args.pyfmu, &args.libpython) {
        (Some(dir), Some(lib)) => PyPlant::load(dir, lib),
        (None, _) => Err("no --pyfmu given".into()),
        (Some(_), None) => Err("--pyfmu needs --libpython".into()),
    }
}

fn main() {
    let args = parse_args();
    let open = |p: &PathBuf| {
        Library::open(p).unwrap_or_else(|e| {
            eprintln!("native: {e}");
            std::process::exit(1)
        })
    };
    let (plant_lib, ctrl_lib) = (open(&args.plant), open(&args.controller));
    let open3 = |p: &PathBuf| {
        Library3::open(p).unwrap_or_else(|e| {
            eprintln!("native: {e}");
            std::process::exit(1)
        })
    };
    let libs3 = match (&args.plant3, &args.controller3) {
        (Some(p), Some(c)) => Some((open3(p), open3(c))),
        _ => None,
    };
    let py_plant = python_plant(&args);
    let mut entries = Vec::new();
    println!(
        "{:<26} {:<19} {:<40} {:>10} {:>10} {:>10} {:>6} {:>10}",
        "group", "fmu", "case", "C ABI ns", "runtime", "model ns", "ratio", "FMI 3.0 ns"
    );
    // The cases --filter (a part of the key) and --only (the whole key) leave in.
    let selected = |key: &str| {
        args.filter
            .as_ref()
            .is_none_or(|f| key.contains(f.as_str()))
            && args.only.as_ref().is_none_or(|k| k == key)
    };
    let mut prepared = Vec::new();
    for case in cases() {
        let key = format!("{} {} {}", case.group, case.unit.name(), case.label);
        if !selected(&key) {
            continue;
        }
        if let Some(n) = args.callgrind {
            let mut ffi = warmed(
                Ffi::new(plant_lib, "plant", plant::GUID),
                Ffi::new(ctrl_lib, "controller", controller::GUID),
                &case,
            );
            run(case.op, case.unit, &mut ffi, n / 10 + 1);
            profiled(case.op, case.unit, &mut ffi, n);
            println!("{key}: {n} calls profiled");
            continue;
        }
        prepared.push(Prepared::new(case, plant_lib, ctrl_lib, libs3, args.target));
    }
    let mut me_prepared = Vec::new();
    for case in me::cases() {
        let key = case.key();
        if !selected(&key) {
            continue;
        }
        if let Some(n) = args.callgrind {
            me::callgrind(&case, plant_lib, ctrl_lib, args.callgrind_model, n);
            println!("{key}: {n} evaluations profiled");
            continue;
        }
        me_prepared.push(me::MePrepared::new(
            case,
            plant_lib,
            ctrl_lib,
            libs3,
            args.target,
        ));
    }
    let mut py_prepared = Vec::new();
    if let (Ok(py), None) = (&py_plant, args.callgrind) {
        for h in PY_STEPS {
            let key = format!("doStep {} h={}", pyfmu::MODEL_IDENTIFIER, fmt_h(h));
            if !selected(&key) {
                continue;
            }
            let target = args.target * PY_BATCH_FACTOR;
            py_prepared.push(PyPrepared::new(py, plant_lib, ctrl_lib, h, target));
        }
    }
    let per_pass = args.runs.div_ceil(PASSES);
    for _ in 0..PASSES {
        for p in prepared.iter_mut() {
            let batch = p.tally.batch;
            let mut samples = std::mem::take(&mut p.tally.samples);
            measure::sample(p, batch, per_pass, &mut samples);
            p.tally.samples = samples;
        }
        for p in me_prepared.iter_mut() {
            let batch = p.tally.batch;
            let mut samples = std::mem::take(&mut p.tally.samples);
            measure::sample(p, batch, per_pass, &mut samples);
            p.tally.samples = samples;
        }
        for p in py_prepared.iter_mut() {
            let batch = p.batch;
            let mut samples = std::mem::take(&mut p.samples);
            measure::sample(p, batch, per_pass, &mut samples);
            p.samples = samples;
        }
    }
    // The counter sees this binary's allocations: one Vec is one allocation.
    let counter_works = no_alloc::allocations(|| drop(black_box(Vec::<u8>::with_capacity(8)))) == 1;
    let mut allocations = serde_json::Map::new();
    let mut allocation_calls = serde_json::Map::new();
    // The heap allocations and calls of a case, summed per group.
    let mut count = |group: &str, (n, calls): (usize, u64)| {
        for (map, n) in [(&mut allocations, n as u64), (&mut allocation_calls, calls)] {
            let slot = map.entry(group).or_insert(json!(0));
            *slot = json!(slot.as_u64().unwrap_or(0) + n);
        }
    };
    for mut p in prepared {
        let outputs = [p.ffi.outputs(), p.inst.outputs(), p.direct.outputs()];
        let same = outputs.iter().all(|o| {
            o.iter()
                .zip(&outputs[0])
                .all(|(a, b)| a.to_bits() == b.to_bits())
        });
        // The FMI 3.0 side made the same calls from the same start: the same numbers.
        let fmi3_outputs = p.ffi3.as_mut().map(Loop::outputs);
        if let Some(o3) = &fmi3_outputs {
            assert!(
                o3.iter()
                    .zip(&outputs[0])
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{} {} {}: the FMI 3.0 side's outputs {o3:?} differ from FMI 2.0's {:?}",
                p.case.group,
                p.case.unit.name(),
                p.case.label,
                outputs[0]
            );
        }
        let case = &p.case;
        let (mut entry, line) = p
            .tally
            .report(case.group, case.unit.name(), &case.label, same);
        entry["h"] = json!(case.h());
        println!("{line}");
        entries.push(entry);
        count(case.group, p.tally.counted());
    }
    for mut p in me_prepared {
        let (entry, line) = p.entry();
        println!("{line}");
        entries.push(entry);
        count("modelExchange", p.tally.counted());
    }
    for mut p in py_prepared {
        let max_difference = p.max_difference();
        let sim_time = p.ours.plant.time();
        let runs = p.samples[0].len();
        let [py_ns, ours_ns] = std::mem::take(&mut p.samples).map(measure::median);
        let speedup = py_ns / ours_ns;
        println!(
            "{:<26} {:<19} {:<40} {:>10.1} {:>10} {:>10} {:>6}  ours {ours_ns:.1} ns: {speedup:.1}x faster; \
             max state difference {max_difference:.2e} after {sim_time:.0} s",
            "doStep",
            pyfmu::MODEL_IDENTIFIER,
            p.label,
            py_ns,
            "-",
            "-",
            "-",
        );
        entries.push(json!({
            "group": "doStep",
            "fmu": pyfmu::MODEL_IDENTIFIER,
            "case": p.label,
            "h": p.h,
            "ffi_ns": py_ns,
            "direct_ns": null,
            "ratio": null,
            "runs": runs,
            "batch": p.batch,
            "ours_fmu": plant::INFO.model_identifier,
            "ours_ffi_ns": ours_ns,
            "pythonfmu_over_ours": speedup,
            "max_state_difference": max_difference,
            "simulated_time_s": sim_time,
            "agreement_tolerance": PY_AGREEMENT,
            "states_agree": max_difference <= PY_AGREEMENT,
        }));
    }
    let python_fmu = match &py_plant {
        Ok(_) => json!({"status": "measured", "fmu": args.pyfmu, "libpython": args.libpython}),
        Err(why) => {
            println!("PythonFMU plant not measured: {why}");
            json!({"status": "not measured", "reason": why})
        }
    };
    let doc = json!({
        "schema": 1,
        "machine": machine(),
        "entries": entries,
        "allocations": allocations,
        "allocations_calls": allocation_calls,
        "allocation_counter_works": counter_works,
        "allocations_counted": "heap allocations (counting global allocator of the benchmark binary) during \
            the timed calls of the runtime (Instance called from Rust) and model drivers after the warm-up, \
            summed per group; the C ABI of the dlopen'ed libraries, with their own allocator, is covered by \
            the FMU crates' no_alloc tests",
        "pythonfmu": python_fmu,
    });
    if let Some(out) = &args.out {
        if let Some(dir) = out.parent() {
            std::fs::create_dir_all(dir).expect("create the output directory");
        }
        let text = serde_json::to_string_pretty(&doc).expect("JSON") + "\n";
        std::fs::write(out, text).unwrap_or_else(|e| {
            eprintln!("native: {}: {e}", out.display());
            std::process::exit(1)
        });
        println!("wrote {}", out.display());
    }
}
