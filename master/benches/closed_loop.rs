//! The native master's closed loop against the FMUs' own calls, per communication step, in one run:
//!
//! - `master`: `Loop::step` over the whole case (the exchange, the record, the doSteps);
//! - `calls`: the same FMI calls (the doSteps and every get/set of the exchange) made directly on the
//!   same initialized units, with nothing else between them;
//! - the allocations inside the master's loop (a counting allocator: the FMUs' own allocations are
//!   in their libraries, which this counter does not see).
//!
//! `cargo bench -p sfjrm_master --bench closed_loop -- DIST [--runs N] [--out FILE]` writes JSON.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use sfjrm_master::{Archive, COLUMNS, Case, Log, Loop, RestToRest, Start, Steps, Unit};

struct Counting;
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator, counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: the caller's layout, as GlobalAlloc requires.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: ptr came from alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: as GlobalAlloc::realloc requires.
        unsafe { System.realloc(ptr, layout, size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

struct Bench {
    name: &'static str,
    /// The case; it runs through the encoder when it gives the sensor's start values.
    case: Case,
}

fn cases() -> Vec<Bench> {
    let remedies = vec![
        ("eps".to_string(), Start::Real(0.01)),
        ("observer_init_from_y".to_string(), Start::Boolean(true)),
    ];
    // The case in fixed steps `h`.
    let fixed = |name, h, case| Bench {
        name,
        case: Case {
            steps: Steps::Fixed(h),
            ..case
        },
    };
    vec![
        fixed(
            "sfc h=1e-3",
            1e-3,
            Case {
                output_feedback: false,
                ..Case::default()
            },
        ),
        fixed(
            "ofc_remedies eps=0.01 h=5e-4",
            5e-4,
            Case {
                ctrl: remedies,
                ..Case::default()
            },
        ),
        fixed(
            "tracking through the encoder h=1e-3",
            1e-3,
            Case {
                ctrl: vec![("eps".to_string(), Start::Real(0.05))],
                reference: Some(RestToRest::new(0.0, 1.0, 0.5, 2.0).expect("a valid move")),
                sensor: Some(vec![("counts_per_rev".to_string(), Start::Integer(4096))]),
                ..Case::default()
            },
        ),
    ]
}

/// The exchange's FMI calls and the doSteps, made directly: what the FMUs cost by themselves.
fn bare_calls(
    case: &Case,
    plant: &Archive,
    ctrl: &Archive,
    sensor: Option<&Archive>,
    n: usize,
) -> f64 {
    let log = Log::default();
    let mut p = Unit::new(plant, "plant", &log).expect("plant");
    let mut c = Unit::new(ctrl, "controller", &log).expect("controller");
    let mut s = sensor.map(|a| Unit::new(a, "sensor", &log).expect("sensor"));
    let of = vec![(
        "output_feedback".to_string(),
        Start::Boolean(case.output_feedback),
    )];
    for (u, values) in [
        (&mut p, &case.plant),
        (&mut c, &[of, case.ctrl.clone()].concat()),
    ] {
        u.setup_experiment(0.0, 1e3).unwrap();
        u.set(values).unwrap();
        u.enter_initialization_mode().unwrap();
    }
    if let (Some(s), Some(values)) = (&mut s, &case.sensor) {
        s.setup_experiment(0.0, 1e3).unwrap();
        s.set(values).unwrap();
        s.enter_initialization_mode().unwrap();
        s.exit_initialization_mode().unwrap();
    }
    p.exit_initialization_mode().unwrap();
    c.exit_initialization_mode().unwrap();
    let names = [
        "theta1", "omega1", "theta2", "omega2", "xi1", "xi2", "xi3", "xi4", "d",
    ];
    let vr_p = p.vr(&names).unwrap();
    let vr_c = c
        .vr(&[
            "u", "u_smc", "s", "xi_hat1", "xi_hat2", "xi_hat3", "xi_hat4",
        ])
        .unwrap();
    let (vr_y, vr_xi, vr_tau) = (
        c.vr(&["y"]).unwrap(),
        c.vr(&["xi1", "xi2", "xi3", "xi4"]).unwrap(),
        p.vr(&["tau"]).unwrap(),
    );
    let vr_ref = c
        .vr(&[
            "theta1_ref",
            "theta1_ref_d1",
            "theta1_ref_d2",
            "theta1_ref_d3",
            "theta1_ref_d4",
        ])
        .unwrap();
    let (vr_theta, vr_measured) = match &s {
        Some(s) => (
            s.vr(&["theta"]).unwrap(),
            s.vr(&["theta_measured"]).unwrap(),
        ),
        None => (vec![], vec![]),
    };
    let h = match case.steps {
        Steps::Fixed(h) => h,
        Steps::Cycle(_) => unreachable!("fixed steps only"),
    };
    let (mut po, mut co, mut m) = ([0.0; 9], [0.0; 7], [0.0]);
    let r = [0.0; 5];
    let start = Instant::now();
    for k in 0..n {
        let t = k as f64 * h;
        p.get_real(&vr_p, &mut po).unwrap();
        let mut y = po[0];
        if let Some(s) = &mut s {
            s.set_real(&vr_theta, &[y]).unwrap();
            s.get_real(&vr_measured, &mut m).unwrap();
            y = m[0];
        }
        c.set_real(&vr_y, &[y]).unwrap();
        if !case.output_feedback {
            c.set_real(&vr_xi, &[po[4], po[5], po[6], po[7]]).unwrap();
        }
        if case.reference.is_some() {
            c.set_real(&vr_ref, &r).unwrap();
        }
        c.get_real(&vr_c, &mut co).unwrap();
        p.set_real(&vr_tau, &[co[0]]).unwrap();
        p.do_step(t, h).unwrap();
        c.do_step(t, h).unwrap();
        if let Some(s) = &mut s {
            s.do_step(t, h).unwrap();
        }
    }
    start.elapsed().as_secs_f64() / n as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let dist = PathBuf::from(args.first().map(String::as_str).unwrap_or("dist"));
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let runs: usize = value("--runs").map_or(7, |r| r.parse().expect("--runs N"));
    let out = value("--out").map(PathBuf::from);
    let mut entries = Vec::new();
    for fmi in [2, 3] {
        let folder = if fmi == 3 {
            dist.join("fmi3")
        } else {
            dist.clone()
        };
        let open = |name: &str| Archive::open(&folder.join(name)).unwrap_or_else(|e| panic!("{e}"));
        let (plant, ctrl, sensor) = (
            open("FlexibleJointPlant.fmu"),
            open("SmcHgoController.fmu"),
            open("EncoderSensor.fmu"),
        );
        for bench in cases() {
            let sensor = bench.case.sensor.is_some().then_some(&sensor);
            let (mut master, mut calls, mut allocations) = (Vec::new(), Vec::new(), 0);
            let mut steps = 0;
            for _ in 0..runs {
                let log = Log::default();
                let mut run =
                    Loop::new(&bench.case, &plant, &ctrl, sensor, &log).expect("the case runs");
                steps = run.len();
                let mut rows = vec![0.0; (steps + 1) * COLUMNS.len()];
                let before = ALLOCATIONS.load(Ordering::Relaxed);
                let start = Instant::now();
                run.run_into(&mut rows).expect("the loop runs");
                let elapsed = start.elapsed().as_secs_f64();
                allocations += ALLOCATIONS.load(Ordering::Relaxed) - before;
                master.push(elapsed / steps as f64);
                calls.push(bare_calls(&bench.case, &plant, &ctrl, sensor, steps));
            }
            let (m, c) = (median(master), median(calls));
            println!(
                "FMI {fmi}.0 {:<38} master {:7.1} ns/step  FMUs' calls {:7.1} ns/step  ratio {:.3}  allocations in the loop {allocations}",
                bench.name,
                m * 1e9,
                c * 1e9,
                m / c
            );
            entries.push(format!(
                "{{\"case\": \"{}\", \"fmi\": {fmi}, \"steps\": {steps}, \"runs\": {runs}, \"master_ns_per_step\": {}, \
                 \"fmu_calls_ns_per_step\": {}, \"ratio\": {}, \"allocations_in_loop\": {allocations}}}",
                bench.name, m * 1e9, c * 1e9, m / c
            ));
        }
    }
    let json = format!("[\n  {}\n]\n", entries.join(",\n  "));
    if let Some(path) = out {
        std::fs::write(&path, json).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}
