//! `EncoderSensor`: a link-angle encoder between plant `theta1` and controller `y`. It samples
//! `theta` at t = k `sample_period` and holds the sample in between, quantizes it to
//! `counts_per_rev` counts per revolution (floor semantics) and adds white Gaussian noise that
//! depends on (`noise_seed`, k) alone (see `noise`). No continuous states; as a Model Exchange
//! FMU its samples are time events, and with `sample_period = 0` its count changes are state
//! events (two event indicators). See docs/sensor.md.

mod generated {
    include!(concat!(env!("OUT_DIR"), "/EncoderSensor.rs"));
}
pub mod noise;

pub use generated::{GUID, INFO, Interfaces, MODEL_DESCRIPTION, Variables, vr};

use crate::fmi::description::ValueRef;
use crate::fmi::persist::{Persist, Reader, Writer};
use crate::fmi::model::{Model, ModelExchange, Report};

/// A time within this fraction of a sample period of k `sample_period` (relative to
/// max(1, |k|), at most 1e-3 of a period) is sample k's time: so that k T computed in floating
/// point, or a time summed from communication steps, meets its sample.
pub const GRID_TOLERANCE: f64 = 1e-9;

/// Sample indices (and counts) are integers held exactly in an f64: |k| <= 2^52.
pub const MAX_INDEX: f64 = 4_503_599_627_370_496.0;

/// A step reaching beyond this many samples from the held one is refused (`check_step`), so that
/// the grid of the step's end (limited to 2 `MAX_INDEX`) is always defined.
pub const MAX_STEP_SAMPLES: f64 = MAX_INDEX;

/// One reading of the encoder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// k: the sample was taken at k `sample_period` (0 when `sample_period` = 0).
    pub index: i64,
    /// n: the quantized reading is n q (0 when `counts_per_rev` = 0); an integer.
    pub count: f64,
    /// theta_measured: n q (or theta) plus the noise of sample k.
    pub value: f64,
}

#[derive(Clone, Debug)]
pub struct EncoderSensor {
    v: Variables,
    /// The latest sample, held until the next; `None` until initialized.
    held: Option<Sample>,
    /// d^k theta / dt^k, k = 1..3, at the current communication point
    /// (`fmi2SetRealInputDerivatives`): the Taylor polynomial of theta over the next step; cleared
    /// when theta is set again or the step ends.
    theta_rates: [f64; 3],
}

impl EncoderSensor {
    /// q = 2 pi / counts_per_rev, or `None` without quantization.
    pub fn quantum(&self) -> Option<f64> {
        (self.v.counts_per_rev > 0)
            .then(|| std::f64::consts::TAU / f64::from(self.v.counts_per_rev))
    }

    /// The latest sample (`None` before initialization).
    pub fn held(&self) -> Option<Sample> {
        self.held
    }

    /// n, the largest integer with n q <= theta (n q as computed in f64, so that a theta equal
    /// to n q reads n, also at negative angles).
    pub fn count_of(&self, theta: f64) -> f64 {
        let Some(q) = self.quantum() else {
            return 0.0;
        };
        // theta / q is within an ulp of the exact quotient: its floor is off by at most 1.
        let n = (theta / q).floor();
        if (n + 1.0) * q <= theta {
            n + 1.0
        } else if n * q > theta {
            n - 1.0
        } else {
            n
        }
    }

    /// The reading of `theta` as sample `index`: quantized, then the noise of (seed, index).
    pub fn measure(&self, theta: f64, index: i64) -> Sample {
        let count = self.count_of(theta);
        let clean = match self.quantum() {
            Some(q) => count * q,
            None => theta,
        };
        let value = if self.v.noise_std > 0.0 {
            let seed = self.v.noise_seed as u32;
            clean + self.v.noise_std * noise::gaussian(seed, index)
        } else {
            clean
        };
        Sample {
            index,
            count,
            value,
        }
    }

    /// Where `time` falls on the sample grid: `(k, true)` if it is sample k's time (within
    /// [`GRID_TOLERANCE`]), else `(floor(time / T), false)`. Requires `sample_period` > 0.
    pub fn grid(&self, time: f64) -> Result<(i64, bool), String> {
        let period = self.v.sample_period;
        let x = time / period;
        if x.is_nan() || x.abs() > 2.0 * MAX_INDEX {
            return Err(format!(
                "time {time} s is sample {x:e} of sample_period = {period} s; sample indices are limited to 2^52"
            ));
        }
        let nearest = x.round();
        let tolerance = (GRID_TOLERANCE * x.abs().max(1.0)).min(1e-3);
        Ok(if (x - nearest).abs() <= tolerance {
            (nearest as i64, true)
        } else {
            (x.floor() as i64, false)
        })
    }

    fn sampled(&self) -> bool {
        self.v.sample_period > 0.0
    }

    /// theta at `s` after the communication point: the Taylor polynomial of the input
    /// derivatives the master set, else theta held.
    pub fn theta_at(&self, s: f64) -> f64 {
        let [d1, d2, d3] = self.theta_rates;
        if self.theta_rates == [0.0; 3] {
            return self.v.theta;
        }
        self.v.theta + s * (d1 + s * (d2 / 2.0 + s * d3 / 6.0))
    }

    /// The reading of `theta` as sample `index`, refused when it is not finite (a count beyond
    /// the range of a double, or a noise that overflows).
    fn finite_reading(&self, theta: f64, index: i64) -> Result<Sample, String> {
        let s = self.measure(theta, index);
        if s.value.is_finite() && s.count.is_finite() {
            return Ok(s);
        }
        Err(format!(
            "the reading of theta = {theta} rad as sample {index} is not finite (counts_per_rev = {}, noise_std = {})",
            self.v.counts_per_rev, self.v.noise_std
        ))
    }

    /// The sample taken at `time` from the input now, if a sample falls at `time` (or at every
    /// call with `sample_period` = 0). A reading that is not finite is `Err` and not kept.
    fn sample_now(&mut self, time: f64) -> Result<(), String> {
        let Some(held) = self.held else {
            return Ok(());
        };
        let index = if !self.sampled() {
            0
        } else {
            match self.grid(time)? {
                (k, true) if k >= held.index => k,
                _ => return Ok(()),
            }
        };
        self.held = Some(self.finite_reading(self.v.theta, index)?);
        Ok(())
    }

    /// The event indicators of the count now: theta - n q and (n + 1) q - theta, both > 0
    /// inside the cell of count n (1 and 1 when the count has no events to locate).
    pub fn indicators(&self) -> [f64; 2] {
        match self.quantum() {
            Some(q) if !self.sampled() => {
                let theta = self.v.theta;
                let n = self.held.map_or_else(|| self.count_of(theta), |s| s.count);
                [theta - n * q, (n + 1.0) * q - theta]
            }
            _ => [1.0, 1.0],
        }
    }
}

/// The serialized sensor: its variables, then the held sample (defined flag, index as a 64-bit
/// two's complement, count, value; zeros when not defined), then the 3 input derivatives of theta.
impl Persist for EncoderSensor {
    fn save(&self, w: &mut Writer) {
        self.v.save(w);
        w.bool(self.held.is_some());
        let s = self.held.unwrap_or(Sample {
            index: 0,
            count: 0.0,
            value: 0.0,
        });
        w.u64(s.index as u64);
        w.f64(s.count);
        w.f64(s.value);
        w.f64s(&self.theta_rates);
    }

    fn load(r: &mut Reader) -> Result<Self, String> {
        let v = Variables::load(r)?;
        let defined = r.bool("the held sample's defined flag")?;
        let index = r.u64("the sample index")? as i64;
        let count = r.finite("the count")?;
        let value = r.finite("the held sample")?;
        let theta_rates = r.finite_array::<3>("the derivatives of theta")?;
        let sensor = EncoderSensor {
            v,
            held: None,
            theta_rates,
        };
        if !defined {
            // One encoding per state: an undefined sample is written as zeros, and only so read.
            if index != 0 || count.to_bits() != 0 || value.to_bits() != 0 {
                return Err("the held sample is undefined, but its fields are not 0".into());
            }
            return Ok(sensor);
        }
        if index.unsigned_abs() as f64 > MAX_INDEX {
            return Err(format!("the sample index {index} is beyond 2^52"));
        }
        if !sensor.sampled() && index != 0 {
            return Err(format!(
                "the sample index is {index}, but sample_period = 0 (index 0)"
            ));
        }
        if count.fract() != 0.0 || count.abs() > MAX_INDEX {
            return Err(format!("the count {count} is not an integer within 2^52"));
        }
        match sensor.quantum() {
            None if count != 0.0 => {
                return Err(format!("the count is {count}, but counts_per_rev = 0"));
            }
            Some(q) if sensor.v.noise_std == 0.0 && value.to_bits() != (count * q).to_bits() => {
                return Err(format!(
                    "the held sample {value} is not its count {count} times q = {q} (noise_std = 0)"
                ));
            }
            _ => {}
        }
        Ok(EncoderSensor {
            held: Some(Sample {
                index,
                count,
                value,
            }),
            ..sensor
        })
    }
}

impl Model for EncoderSensor {
    generated_items!();

    fn new(v: Variables) -> Self {
        EncoderSensor {
            v,
            held: None,
            theta_rates: [0.0; 3],
        }
    }

    /// theta_measured is the held sample; before initialization, the sample the encoder would
    /// take now.
    fn update(&mut self, time: f64) {
        self.v.theta_measured = match self.held {
            Some(s) => s.value,
            None => {
                let index = match self.sampled() {
                    true => self.grid(time).map_or(0, |(k, _)| k),
                    false => 0,
                };
                self.measure(self.v.theta, index).value
            }
        };
    }

    fn initialize(&mut self, start_time: f64, _report: &mut dyn Report) -> Result<(), String> {
        let v = &self.v;
        if v.noise_std > 0.0 && !self.sampled() {
            return Err(format!(
                "noise_std = {} needs sample_period > 0: with sample_period = 0 the encoder is read at every communication point, so its noise would depend on the master's step; set sample_period > 0 or noise_std = 0",
                v.noise_std
            ));
        }
        let index = match self.sampled() {
            true => self.grid(start_time)?.0,
            false => 0,
        };
        if index.unsigned_abs() as f64 > MAX_INDEX {
            return Err(format!(
                "the start time {start_time} s is sample {index} of sample_period = {} s; sample indices are limited to 2^52",
                v.sample_period
            ));
        }
        self.held = Some(self.finite_reading(self.v.theta, index)?);
        Ok(())
    }

    /// A reading that is not finite is not kept (the next step fails on it).
    fn communication_point(&mut self, time: f64) {
        let _ = self.sample_now(time);
    }

    fn check_step(&self, step: f64) -> Result<(), String> {
        let Some(held) = self.held.filter(|_| self.sampled()) else {
            return Ok(());
        };
        let reach = held.index.unsigned_abs() as f64 + step / self.v.sample_period;
        if reach > MAX_STEP_SAMPLES {
            return Err(format!(
                "a step of {step} s reaches sample {reach:e} of sample_period = {} s; sample indices are limited to 2^52",
                self.v.sample_period
            ));
        }
        Ok(())
    }

    /// The sample at the communication point t (from the input now), then the last sample
    /// strictly inside (t, t + h), from theta as held from t (or its Taylor polynomial); one at
    /// t + h is taken there.
    fn do_step(&mut self, time: f64, step: f64, _report: &mut dyn Report) -> Result<(), String> {
        self.sample_now(time)?;
        let Some(held) = self.held else {
            return Err("the sensor was not initialized".into());
        };
        if self.sampled() {
            let (k_end, at_end) = self.grid(time + step)?;
            let last = if at_end { k_end - 1 } else { k_end };
            if last > held.index {
                let theta = self.theta_at(last as f64 * self.v.sample_period - time);
                self.held = Some(self.finite_reading(theta, last)?);
            }
        }
        self.theta_rates = [0.0; 3];
        Ok(())
    }

    fn set_input_derivative(&mut self, _vr: ValueRef, order: i32, value: f64) {
        self.theta_rates[order as usize - 1] = value;
    }

    fn value_set(&mut self, vr: ValueRef) {
        if vr == vr::theta {
            self.theta_rates = [0.0; 3];
        }
    }
}

impl ModelExchange for EncoderSensor {
    fn check_model_exchange(&self) -> Result<(), String> {
        if !self.sampled() && self.quantum().is_none() {
            return Err("sample_period = 0 with counts_per_rev = 0 makes the encoder a continuous pass-through of theta, which its discrete output cannot be in Model Exchange: connect plant theta1 directly to controller y (or set sample_period > 0 or counts_per_rev > 0)".into());
        }
        Ok(())
    }

    /// At a time event k T: sample k from theta now. With `sample_period` = 0: the count of
    /// theta now (a state event at a cell edge).
    fn event_update(&mut self, time: f64) -> Result<(), String> {
        let Some(held) = self.held else {
            return Ok(());
        };
        if !self.sampled() {
            self.held = Some(self.finite_reading(self.v.theta, 0)?);
            return Ok(());
        }
        let (k, on_grid) = self.grid(time)?;
        if k > held.index || (on_grid && k == held.index) {
            self.held = Some(self.finite_reading(self.v.theta, k)?);
        }
        Ok(())
    }

    fn next_event_time(&self) -> Option<f64> {
        let held = self.held?;
        self.sampled()
            .then(|| (held.index + 1) as f64 * self.v.sample_period)
    }

    fn event_indicators(&self, _time: f64, z: &mut [f64]) {
        z.copy_from_slice(&self.indicators());
    }
}

#[cfg(test)]
mod tests;
