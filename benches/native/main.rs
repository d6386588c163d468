//! Native benchmark of the two FMUs (`cargo xtask bench`, or
//! `cargo bench --bench native -- --plant LIB.so --controller LIB.so --out FILE.json`).
//!
//! Each case is measured on three drivers doing identical work (see `drivers`): the packaged
//! library through its C ABI (dlopen/dlsym, as an importer calls it), the safe runtime from Rust,
//! and the model alone (the floor). Before measuring, each side sets its instances up as a master
//! does and runs the closed loop for 0.2 s from the paper's x(0), so that the state is a closed
//! loop's and not a start value. Figures are medians over interleaved runs (`measure`), in ns per
//! call; the sides' outputs are compared bit for bit at the end of each case.

mod api;
mod drivers;
mod measure;

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use serde_json::{Value, json};
use sfjrm::fmi::ValueRef;
use sfjrm::models::controller::{self, SmcHgoController, vr as cvr};
use sfjrm::models::plant::{self, FlexibleJointPlant, vr as pvr};

use api::{Ffi, Library};
use drivers::{CONTROLLER_INPUTS, CONTROLLER_OUTPUTS, Config, Direct, Fmu, Inst, Loop};
use drivers::{PLANT_INPUTS, PLANT_OUTPUTS};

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
    for h in steps {
        add(
            "doStep",
            Unit::Plant,
            format!("h={}", fmt_h(h)),
            Op::DoStep(h),
            default,
        );
    }
    for h in steps {
        let sfc = Config {
            output_feedback: false,
            ..default
        };
        add(
            "doStep",
            Unit::Controller,
            format!("SFC h={}", fmt_h(h)),
            Op::DoStep(h),
            sfc,
        );
        for eps in [0.01, 0.001] {
            for order in 0..=3 {
                let config = Config {
                    eps,
                    order,
                    ..default
                };
                let label = format!("OFC eps={eps} order {order} h={}", fmt_h(h));
                add("doStep", Unit::Controller, label, Op::DoStep(h), config);
            }
            let config = Config {
                eps,
                derivatives: true,
                ..default
            };
            let label = format!("OFC eps={eps} input derivatives h={}", fmt_h(h));
            add("doStep", Unit::Controller, label, Op::DoStep(h), config);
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
    add(
        "getReal",
        Unit::Plant,
        "1 output (theta1)".into(),
        Op::GetReal(&PLANT_OUTPUTS[..1]),
        ofc,
    );
    add(
        "getReal",
        Unit::Plant,
        "all 9 outputs".into(),
        Op::GetReal(&PLANT_OUTPUTS),
        ofc,
    );
    add(
        "getReal",
        Unit::Controller,
        "1 output (u)".into(),
        Op::GetReal(&CONTROLLER_OUTPUTS[..1]),
        ofc,
    );
    add(
        "getReal",
        Unit::Controller,
        "all 7 outputs".into(),
        Op::GetReal(&CONTROLLER_OUTPUTS),
        ofc,
    );
    add(
        "setReal",
        Unit::Plant,
        "1 input (tau)".into(),
        Op::SetReal(&PLANT_INPUTS[..1]),
        ofc,
    );
    add(
        "setReal",
        Unit::Plant,
        "all 2 inputs".into(),
        Op::SetReal(&PLANT_INPUTS),
        ofc,
    );
    add(
        "setReal",
        Unit::Controller,
        "1 input (y)".into(),
        Op::SetReal(&CONTROLLER_INPUTS[..1]),
        ofc,
    );
    add(
        "setReal",
        Unit::Controller,
        "all 5 inputs".into(),
        Op::SetReal(&CONTROLLER_INPUTS),
        ofc,
    );
    add(
        "getRealOutputDerivatives",
        Unit::Plant,
        "theta1 orders 1..3".into(),
        Op::OutputDerivatives,
        ofc,
    );
    add(
        "setRealInputDerivatives",
        Unit::Controller,
        "y orders 1..3".into(),
        Op::InputDerivatives,
        ofc,
    );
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

/// A loop on any drivers, warmed up along the closed loop.
fn warmed<P: Fmu, C: Fmu>(plant: P, ctrl: C, case: &Case) -> Loop<P, C> {
    let mut l = Loop::new(plant, ctrl, case.config);
    let h = case.warm_up_step();
    let n = (WARM_UP_TIME / h).round() as u64;
    for _ in 0..n {
        l.step(h);
    }
    // The derivatives the controller gets at this point (for the input-derivative cases).
    l.plant
        .output_derivatives(&[pvr::theta1; 3], &ORDERS, &mut l.dy);
    l
}

/// One case on its three drivers, warmed up and calibrated, with the samples so far.
struct Prepared {
    case: Case,
    ffi: Loop<Ffi, Ffi>,
    inst: Loop<Inst<FlexibleJointPlant>, Inst<SmcHgoController>>,
    direct: Loop<Direct<FlexibleJointPlant>, Direct<SmcHgoController>>,
    batch: u64,
    samples: [Vec<f64>; 3],
}

impl Prepared {
    fn new(case: Case, plant_lib: Library, ctrl_lib: Library, target: Duration) -> Self {
        let ffi = warmed(
            Ffi::new(plant_lib, "plant", plant::GUID),
            Ffi::new(ctrl_lib, "controller", controller::GUID),
            &case,
        );
        let inst = warmed(Inst::new("plant"), Inst::new("controller"), &case);
        let direct = warmed(Direct::new(), Direct::new(), &case);
        let mut p = Prepared {
            case,
            ffi,
            inst,
            direct,
            batch: 0,
            samples: Default::default(),
        };
        p.batch = measure::calibrate(&mut p, target);
        p
    }
}

impl measure::Sides for Prepared {
    fn sides(&self) -> usize {
        3
    }

    fn run(&mut self, side: usize, n: u64) {
        let (op, unit) = (self.case.op, self.case.unit);
        match side {
            0 => run(op, unit, &mut self.ffi, n),
            1 => run(op, unit, &mut self.inst, n),
            _ => run(op, unit, &mut self.direct, n),
        }
    }
}

/// The rounds of each case are spread over this many passes through all cases.
const PASSES: usize = 10;

struct Args {
    plant: PathBuf,
    controller: PathBuf,
    out: Option<PathBuf>,
    runs: usize,
    target: Duration,
    filter: Option<String>,
    only: Option<String>,
    callgrind: Option<u64>,
}

fn usage() -> ! {
    eprintln!(
        "usage: native --plant LIB.so --controller LIB.so [--out FILE.json] [--runs N] \
         [--batch-ms MS] [--filter TEXT] [--only 'GROUP FMU CASE'] [--callgrind N]\n\
         --callgrind N: run N calls of each selected case through the C ABI only, inside\n\
         `profiled`, for valgrind --tool=callgrind --collect-atstart=no --toggle-collect='*profiled*'"
    );
    std::process::exit(2)
}

fn parse_args() -> Args {
    let mut args = Args {
        plant: PathBuf::new(),
        controller: PathBuf::new(),
        out: None,
        runs: 30,
        target: Duration::from_millis(2),
        filter: None,
        only: None,
        callgrind: None,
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
            "--out" => args.out = Some(value.into()),
            "--runs" => args.runs = (number(&value) as usize).max(1),
            "--batch-ms" => args.target = Duration::from_secs_f64(number(&value).max(0.01) / 1e3),
            "--filter" => args.filter = Some(value),
            "--only" => args.only = Some(value),
            "--callgrind" => args.callgrind = Some(number(&value) as u64),
            _ => {
                eprintln!("native: unknown argument {flag}");
                usage()
            }
        }
    }
    if args.plant.as_os_str().is_empty() || args.controller.as_os_str().is_empty() {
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

fn main() {
    let args = parse_args();
    let open = |p: &PathBuf| {
        Library::open(p).unwrap_or_else(|e| {
            eprintln!("native: {e}");
            std::process::exit(1)
        })
    };
    let (plant_lib, ctrl_lib) = (open(&args.plant), open(&args.controller));
    let mut entries = Vec::new();
    println!(
        "{:<26} {:<19} {:<40} {:>10} {:>10} {:>10} {:>6}",
        "group", "fmu", "case", "C ABI ns", "runtime", "model ns", "ratio"
    );
    let mut prepared = Vec::new();
    for case in cases() {
        let key = format!("{} {} {}", case.group, case.unit.name(), case.label);
        if args
            .filter
            .as_ref()
            .is_some_and(|f| !key.contains(f.as_str()))
            || args.only.as_ref().is_some_and(|k| *k != key)
        {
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
        prepared.push(Prepared::new(case, plant_lib, ctrl_lib, args.target));
    }
    let per_pass = args.runs.div_ceil(PASSES);
    for _ in 0..PASSES {
        for p in prepared.iter_mut() {
            let batch = p.batch;
            let mut samples = std::mem::take(&mut p.samples);
            measure::sample(p, batch, per_pass, &mut samples);
            p.samples = samples;
        }
    }
    for mut p in prepared {
        let outputs = [p.ffi.outputs(), p.inst.outputs(), p.direct.outputs()];
        let same = outputs.iter().all(|o| {
            o.iter()
                .zip(&outputs[0])
                .all(|(a, b)| a.to_bits() == b.to_bits())
        });
        let runs = p.samples[0].len();
        let [ffi_ns, inst_ns, direct_ns] = std::mem::take(&mut p.samples).map(measure::median);
        let ratio = ffi_ns / direct_ns;
        let case = &p.case;
        println!(
            "{:<26} {:<19} {:<40} {:>10.1} {:>10.1} {:>10.1} {:>6.2}{}",
            case.group,
            case.unit.name(),
            case.label,
            ffi_ns,
            inst_ns,
            direct_ns,
            ratio,
            if same { "" } else { "  (outputs differ!)" }
        );
        entries.push(json!({
            "group": case.group,
            "fmu": case.unit.name(),
            "case": case.label,
            "h": case.h(),
            "ffi_ns": ffi_ns,
            "direct_ns": direct_ns,
            "ratio": ratio,
            "runs": runs,
            "instance_ns": inst_ns,
            "batch": p.batch,
            "same_outputs": same,
        }));
    }
    let doc = json!({"schema": 1, "machine": machine(), "entries": entries});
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
