//! `cargo xtask publish`: copy the results files the docs quote from `results/` into
//! `docs/results/`, so that every figure in the docs comes from a file a job wrote (and
//! `tests/test_docs.py` can check the quotes against it).

use std::fs;

use crate::{Result, root};

/// (written by a job under `results/`, copied to under `docs/results/`, the command that writes it).
const FILES: &[(&str, &str, &str)] = &[
    ("closed_loop.txt", "closed_loop.txt", "cargo xtask run"),
    ("closed_loop.png", "closed_loop.png", "cargo xtask run"),
    ("tracking.png", "tracking.png", "cargo xtask run"),
    ("sensor/summary.md", "sensor.md", "cargo xtask sensor"),
    (
        "sensor/sensor_heat_maps.png",
        "sensor_heat_maps.png",
        "cargo xtask sensor",
    ),
    (
        "sensor/sensor_curves.png",
        "sensor_curves.png",
        "cargo xtask sensor",
    ),
    (
        "step_table.md",
        "step_table.md",
        ".venv/bin/python -m sfjrm_cosim step-table",
    ),
    ("paper/summary.md", "paper.md", "cargo xtask paper"),
    (
        "campaign/summary.md",
        "campaign.md",
        "cargo xtask campaign --n 10000",
    ),
    (
        "campaign/verdicts.png",
        "campaign_verdicts.png",
        "cargo xtask campaign --n 10000",
    ),
    (
        "campaign/convergence.md",
        "campaign_convergence.md",
        "cargo xtask campaign --check-convergence 30 --controller sfc --controller ofc_remedies --controller ofc_eps0.1 --controller ofc_remedies_eps0.001",
    ),
    (
        "campaign/sweep/summary.md",
        "sweep.md",
        "cargo xtask campaign --sweep disturbance_bound=5,10,20,50,100,200,400",
    ),
    (
        "campaign/sweep/sweep.png",
        "sweep.png",
        "cargo xtask campaign --sweep disturbance_bound=5,10,20,50,100,200,400",
    ),
    ("bench.md", "bench.md", "cargo xtask bench"),
    ("ssp_comparison.md", "ssp_comparison.md", "cargo xtask test"),
    (
        "convergence_orders.md",
        "convergence_orders.md",
        "cargo xtask test",
    ),
    ("win64.md", "win64.md", "cargo xtask test"),
    ("aarch64.md", "aarch64.md", "cargo xtask test"),
    ("encoder_sensor.md", "encoder_sensor.md", "cargo xtask test"),
];

/// The hardware of `cargo xtask design` whose folders `results/design/<name>/` are published whole
/// (summary.md, pareto.png, sensitivity.png) beside the table `design/summary.md`.
const DESIGNS: &[(&str, &str)] = &[
    ("ideal", "cargo xtask design --sensor all"),
    ("enc16", "cargo xtask design --sensor all"),
    ("enc12", "cargo xtask design --sensor all"),
    ("enc10", "cargo xtask design --sensor all"),
    ("noise1e-5", "cargo xtask design --sensor all"),
    ("noise1e-4", "cargo xtask design --sensor all"),
    ("noise1e-3", "cargo xtask design --sensor all"),
    (
        "continuous",
        "cargo xtask design --sensor continuous --grid 2 --space ... (docs/design.md)",
    ),
    (
        "enc14",
        "cargo xtask design --counts-per-rev 16384 --name enc14",
    ),
    (
        "enc12_T0.0005",
        "cargo xtask design --sensor enc12 --sample-period 5e-4",
    ),
];

/// Every (from, to, command) to copy: `FILES` and the design's folders.
fn files() -> Vec<(String, String, String)> {
    let mut out: Vec<_> = FILES
        .iter()
        .map(|(a, b, c)| (a.to_string(), b.to_string(), c.to_string()))
        .collect();
    out.push((
        "design/summary.md".into(),
        "design/summary.md".into(),
        "cargo xtask design --sensor all".into(),
    ));
    for (name, command) in DESIGNS {
        for file in ["summary.md", "pareto.png", "sensitivity.png"] {
            let path = format!("design/{name}/{file}");
            out.push((path.clone(), path, command.to_string()));
        }
    }
    out
}

pub fn publish() -> Result {
    let root = root();
    let to = root.join("docs/results");
    let mut missing = Vec::new();
    for (from, name, command) in files() {
        let source = root.join("results").join(&from);
        if !source.is_file() {
            missing.push(format!("results/{from} (run `{command}`)"));
            continue;
        }
        let target = to.join(&name);
        let folder = target.parent().unwrap_or(&to);
        fs::create_dir_all(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
        fs::copy(&source, &target).map_err(|e| format!("{}: {e}", source.display()))?;
        eprintln!("xtask: results/{from} -> docs/results/{name}");
    }
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "not copied, not written yet: {}",
            missing.join(", ")
        ))
    }
}
