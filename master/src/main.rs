//! `sfjrm-master`: co-simulate the closed loop of the flexible-joint robot from FMI 2.0 or FMI 3.0
//! Co-Simulation archives and write one CSV row per communication point.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use sfjrm_master::{Archive, COLUMNS, Case, RestToRest, Start, Steps, cosimulate};

/// Co-simulate plant -> (encoder ->) controller -> plant, as the Python package's fmpy master does.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// The plant's archive (FlexibleJointPlant.fmu, FMI 2.0 or 3.0).
    #[arg(long)]
    plant: PathBuf,
    /// The controller's archive (SmcHgoController.fmu).
    #[arg(long)]
    controller: PathBuf,
    /// An encoder's archive (EncoderSensor.fmu) between the plant's theta1 and the controller's y.
    #[arg(long)]
    sensor: Option<PathBuf>,
    /// The communication step [s]; several, comma-separated, are used in turn.
    #[arg(long, default_value = "1e-4", value_delimiter = ',')]
    step: Vec<f64>,
    #[arg(long, default_value_t = 10.0)]
    stop_time: f64,
    /// Connect the plant's xi1..xi4 to the controller (state feedback) instead of observing them.
    #[arg(long)]
    state_feedback: bool,
    /// Pass the plant's derivatives of theta1 as the controller's input derivatives of y (FMI 2.0).
    #[arg(long)]
    derivatives: bool,
    /// Keep the connected inputs at 0 at initialization and over the first step.
    #[arg(long)]
    inputs_start_at_zero: bool,
    /// A start value: plant.NAME=V, controller.NAME=V or sensor.NAME=V (true/false, an integer or a
    /// number); repeat for more.
    #[arg(long = "set", value_name = "UNIT.NAME=VALUE")]
    set: Vec<String>,
    /// Track a rest-to-rest move: R0,R1,START,DURATION (rad, rad, s, s).
    #[arg(long, value_name = "R0,R1,START,DURATION")]
    reference: Option<String>,
    /// The CSV file to write (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn start_value(text: &str) -> Start {
    match text {
        "true" | "True" => Start::Boolean(true),
        "false" | "False" => Start::Boolean(false),
        _ => text
            .parse::<i64>()
            .map(Start::Integer)
            .unwrap_or_else(|_| Start::Real(text.parse().unwrap_or(f64::NAN))),
    }
}

fn case(args: &Args) -> Result<Case, String> {
    let mut case = Case {
        steps: if args.step.len() == 1 {
            Steps::Fixed(args.step[0])
        } else {
            Steps::Cycle(args.step.clone())
        },
        stop_time: args.stop_time,
        output_feedback: !args.state_feedback,
        derivatives: args.derivatives,
        inputs_start_at_zero: args.inputs_start_at_zero,
        sensor: args.sensor.as_ref().map(|_| Vec::new()),
        ..Case::default()
    };
    for text in &args.set {
        let (target, value) = text
            .split_once('=')
            .ok_or(format!("--set {text}: expected UNIT.NAME=VALUE"))?;
        let (unit, name) = target
            .split_once('.')
            .ok_or(format!("--set {text}: expected UNIT.NAME=VALUE"))?;
        let value = start_value(value.trim());
        if let Start::Real(x) = value
            && x.is_nan()
        {
            return Err(format!(
                "--set {text}: the value is not true, false or a number"
            ));
        }
        let entry = (name.to_string(), value);
        match unit {
            "plant" => case.plant.push(entry),
            "controller" => case.ctrl.push(entry),
            "sensor" => case
                .sensor
                .as_mut()
                .ok_or(format!("--set {text}: no --sensor given"))?
                .push(entry),
            _ => {
                return Err(format!(
                    "--set {text}: the unit is plant, controller or sensor, not {unit:?}"
                ));
            }
        }
    }
    if let Some(text) = &args.reference {
        let r: Vec<f64> = text
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .unwrap_or_default();
        let [r0, r1, start, duration] = r[..] else {
            return Err(format!(
                "--reference {text}: expected four numbers R0,R1,START,DURATION"
            ));
        };
        case.reference = Some(
            RestToRest::new(r0, r1, start, duration).map_err(|e| format!("--reference: {e}"))?,
        );
    }
    Ok(case)
}

fn run(args: &Args) -> Result<(), String> {
    let case = case(args)?;
    let open = |p: &PathBuf| Archive::open(p).map_err(|e| e.to_string());
    let (plant, ctrl) = (open(&args.plant)?, open(&args.controller)?);
    let sensor = args.sensor.as_ref().map(open).transpose()?;
    let result = cosimulate(&case, &plant, &ctrl, sensor.as_ref()).map_err(|e| e.to_string())?;
    let mut text = COLUMNS.join(",");
    text.push('\n');
    for row in result.rows() {
        let cells: Vec<String> = row.iter().map(f64::to_string).collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    match &args.out {
        Some(path) => std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display())),
        None => std::io::stdout()
            .write_all(text.as_bytes())
            .map_err(|e| e.to_string()),
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("sfjrm-master: {e}");
            ExitCode::FAILURE
        }
    }
}
