//! What the benchmark's masters call, whichever way they drive a model (the C ABI of FMI 2.0 or
//! 3.0, the safe runtime, the model alone): a co-simulation FMU and a model-exchange right-hand
//! side. Every driver implements these; nothing here imports a driver.

use sfjrm::fmi::ValueRef;

/// Both models have four continuous states.
pub const STATES: usize = 4;

/// What a master does with an FMU, as far as the benchmark needs it.
pub trait Fmu {
    fn enter_initialization_mode(&mut self);
    fn exit_initialization_mode(&mut self);
    fn set_integer(&mut self, vr: ValueRef, value: i32);
    fn set_boolean(&mut self, vr: ValueRef, value: bool);
    fn get_reals(&mut self, vrs: &[ValueRef], out: &mut [f64]);
    fn set_reals(&mut self, vrs: &[ValueRef], values: &[f64]);
    fn set_input_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], values: &[f64]);
    fn output_derivatives(&mut self, vrs: &[ValueRef], orders: &[i32], out: &mut [f64]);
    /// `fmi2DoStep` from `t` (the end of the previous step, to rounding) over `h`.
    fn do_step_at(&mut self, t: f64, h: f64);
    /// The end of the last step.
    fn time(&self) -> f64;
    /// `fmi2DoStep` from the instance's current time over `h`.
    #[inline(always)]
    fn do_step(&mut self, h: f64) {
        self.do_step_at(self.time(), h);
    }
}

/// A model-exchange instance as the solver's right-hand side.
pub trait Rhs {
    /// `fmi2NewDiscreteStates` and `fmi2EnterContinuousTimeMode` after initialization.
    fn enter_continuous_time_mode(&mut self);
    /// One evaluation: the derivatives `dx` of the states `x` at time `t`.
    fn rhs(&mut self, t: f64, x: &[f64; STATES], dx: &mut [f64; STATES]);
}
