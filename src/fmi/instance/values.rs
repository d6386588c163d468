//! The value entry points of the instance: `fmi2Get*`/`fmi2Set*` of Real, Integer, Boolean
//! (String: refused), and the input and output derivatives, with the checks of a value
//! reference, its type, whether it may be set in this state, and the value.

use crate::fmi::description::{
    Causality, Initial, ValueRef, VarType, Variability, Variable, VariableStore,
};
use crate::fmi::logging::Status;
use crate::fmi::model::{Model, Value};
use crate::fmi::state_machine::{Call, State};

use super::{Instance, MAX_INPUT_DERIVATIVE_ORDER, ToStatus};

/// The three value types with typed storage, so get/set are written once.
pub trait Scalar: Copy {
    const TY: VarType;
    fn get(store: &impl VariableStore, vr: ValueRef) -> Option<Self>;
    fn slot(store: &mut impl VariableStore, vr: ValueRef) -> Option<&mut Self>;
    fn value(self) -> Value;
    /// A Real value as this type (`None` for the other types).
    fn from_real(x: f64) -> Option<Self>;
}

/// A [`Scalar`]: its `VarType` and `Value` variant, the store's getter and slot of the type, and
/// its `from_real`.
macro_rules! scalar {
    ($ty:ty, $variant:ident, $get:ident, $slot:ident, |$x:pat_param| $from_real:expr) => {
        impl Scalar for $ty {
            const TY: VarType = VarType::$variant;
            fn get(store: &impl VariableStore, vr: ValueRef) -> Option<Self> {
                store.$get(vr)
            }
            fn slot(store: &mut impl VariableStore, vr: ValueRef) -> Option<&mut Self> {
                store.$slot(vr)
            }
            fn value(self) -> Value {
                Value::$variant(self)
            }
            fn from_real($x: f64) -> Option<Self> {
                $from_real
            }
        }
    };
}

scalar!(f64, Real, real, real_mut, |x| Some(x));
scalar!(i32, Integer, integer, integer_mut, |_| None);
scalar!(bool, Boolean, boolean, boolean_mut, |_| None);

/// May a variable be set in this state? (FMI 2.0, sections 3.2.3 and 4.2.4, and the table in
/// 2.2.7.)
fn settable(v: &Variable, state: State) -> Result<(), &'static str> {
    match v.causality {
        Causality::Output | Causality::CalculatedParameter | Causality::Independent => {
            return Err("is computed by the model and cannot be set");
        }
        Causality::Local => return Err("is internal and cannot be set"),
        Causality::Parameter | Causality::Input => {}
    }
    if v.variability == Variability::Constant {
        return Err("is a constant");
    }
    match state {
        State::Instantiated => Ok(()),
        State::InitializationMode
            if v.initial == Initial::Exact || v.causality == Causality::Input =>
        {
            Ok(())
        }
        State::InitializationMode => Err("cannot be set in initialization mode"),
        // Model Exchange: in continuous-time mode only the continuous inputs change (FMI 2.0,
        // section 3.2.3); tunable parameters wait for event mode.
        State::ContinuousTimeMode
            if v.causality == Causality::Input && v.variability == Variability::Continuous =>
        {
            Ok(())
        }
        State::ContinuousTimeMode => Err(
            "cannot be set in continuous-time mode (only continuous inputs can; use event mode)",
        ),
        _ if v.causality == Causality::Input => Ok(()),
        _ if v.variability == Variability::Tunable => Ok(()),
        _ => Err("cannot be set after initialization (set it before fmi2ExitInitializationMode)"),
    }
}

/// The checks of a value a variable may hold, beyond its type and whether it may be set now:
/// finite, within the XML's min/max, and the model's own check. `Err` names the variable.
pub(super) fn check_value<M: Model>(model: &M, v: &Variable, value: Value) -> Result<(), String> {
    if let Value::Real(x) = value
        && !x.is_finite()
    {
        return Err(format!("variable \"{}\": value {x} is not finite", v.name));
    }
    let x = match value {
        Value::Real(x) => x,
        Value::Integer(i) => f64::from(i),
        Value::Boolean(_) => 0.0,
    };
    if v.min.is_some_and(|min| x < min) || v.max.is_some_and(|max| x > max) {
        return Err(format!(
            "variable \"{}\": value {x} is outside [{}, {}]",
            v.name,
            v.min.unwrap_or(f64::NEG_INFINITY),
            v.max.unwrap_or(f64::INFINITY)
        ));
    }
    model
        .check(v.vr, value)
        .map_err(|why| format!("variable \"{}\": {why}", v.name))
}

/// The value of any variable of a store, as a [`Value`].
pub(super) fn value_of(store: &impl VariableStore, v: &Variable) -> Option<Value> {
    match v.ty {
        VarType::Real => store.real(v.vr).map(Value::Real),
        VarType::Integer => store.integer(v.vr).map(Value::Integer),
        VarType::Boolean => store.boolean(v.vr).map(Value::Boolean),
        VarType::String => None,
    }
}

impl<M: Model> Instance<M> {
    /// Reads `vrs` into `put(i, value)`; stops at the first unknown or mistyped reference.
    pub fn get_with<T: Scalar>(
        &mut self,
        call: Call,
        vrs: &[ValueRef],
        mut put: impl FnMut(usize, T),
    ) -> Status {
        Self::entry(self, call, |inst| {
            inst.refresh();
            for (i, vr) in vrs.iter().enumerate() {
                let v = inst.known(call, *vr, T::TY)?;
                let value = T::get(inst.model.variables(), *vr)
                    .or_else(|| T::from_real(inst.fmi3_value(v)));
                put(i, value.expect("generated table and store agree"));
            }
            Ok(())
        })
        .to_status()
    }

    fn check_set<T: Scalar>(&self, call: Call, vr: ValueRef, value: T) -> Result<(), Status> {
        let v = self.known(call, vr, T::TY)?;
        if let Err(why) = settable(v, self.state) {
            return Err(self.error(
                call,
                format_args!("variable \"{}\" ({}) {why}", v.name, v.kind()),
            ));
        }
        check_value(&self.model, v, value.value()).map_err(|why| self.error(call, why))
    }

    /// Sets `vrs` to `value(i)`: checks every value first and stores them only if all are
    /// acceptable, so a refused call changes nothing.
    pub fn set_with<T: Scalar>(
        &mut self,
        call: Call,
        vrs: &[ValueRef],
        value: impl Fn(usize) -> T,
    ) -> Status {
        Self::entry(self, call, |inst| {
            for (i, vr) in vrs.iter().enumerate() {
                inst.check_set(call, *vr, value(i))?;
            }
            for (i, vr) in vrs.iter().enumerate() {
                let slot = T::slot(inst.model.variables_mut(), *vr);
                *slot.expect("generated table and store agree") = value(i);
                inst.model.value_set(*vr);
            }
            inst.dirty |= !vrs.is_empty();
            Ok(())
        })
        .to_status()
    }

    /// The models have no String variables: any value reference is refused.
    pub fn string_access(&mut self, call: Call, vrs: &[ValueRef]) -> Status {
        Self::entry(self, call, |inst| match vrs.first() {
            None => Ok(()),
            Some(vr) => {
                inst.known(call, *vr, VarType::String)?;
                unreachable!("build.rs refuses String variables")
            }
        })
        .to_status()
    }

    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[ValueRef],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        let call = Call::SetInputDerivatives;
        Self::entry(self, call, |inst| {
            if !M::INFO.can_interpolate_inputs {
                return Err(inst.error(
                    call,
                    "this FMU does not interpolate inputs (canInterpolateInputs = false)",
                ));
            }
            for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
                inst.check_input_derivative(call, *vr, *order, *value)?;
            }
            for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
                inst.model.set_input_derivative(*vr, *order, *value);
            }
            Ok(())
        })
        .to_status()
    }

    fn check_input_derivative(
        &self,
        call: Call,
        vr: ValueRef,
        order: i32,
        value: f64,
    ) -> Result<(), Status> {
        let max = MAX_INPUT_DERIVATIVE_ORDER;
        let v = self.derivative_of(call, vr, (Causality::Input, "input"), order, (max, ""))?;
        if !value.is_finite() {
            return Err(self.error(
                call,
                format_args!("variable \"{}\": derivative {value} is not finite", v.name),
            ));
        }
        Ok(())
    }

    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[ValueRef],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        let call = Call::GetOutputDerivatives;
        Self::entry(self, call, |inst| {
            inst.refresh();
            for ((vr, order), slot) in vrs.iter().zip(orders).zip(out.iter_mut()) {
                *slot = inst.output_derivative(call, *vr, *order)?;
            }
            Ok(())
        })
        .to_status()
    }

    fn output_derivative(&self, call: Call, vr: ValueRef, order: i32) -> Result<f64, Status> {
        let max = (
            M::INFO.max_output_derivative_order,
            " (maxOutputDerivativeOrder)",
        );
        let v = self.derivative_of(call, vr, (Causality::Output, "output"), order, max)?;
        self.model.output_derivative(vr, order).ok_or_else(|| {
            self.error(
                call,
                format_args!("variable \"{}\": no derivative of order {order}", v.name),
            )
        })
    }

    /// The Real variable `vr` whose derivative of `order` is set or read: `Err` (logged) unless
    /// it has the causality (named as in the message) and the order is in 1..=max (the message's
    /// words after the max say where it comes from).
    fn derivative_of(
        &self,
        call: Call,
        vr: ValueRef,
        (causality, name): (Causality, &str),
        order: i32,
        (max, source): (i32, &str),
    ) -> Result<&'static Variable, Status> {
        let v = self.known(call, vr, VarType::Real)?;
        if v.causality != causality {
            return Err(self.error(
                call,
                format_args!("variable \"{}\" ({}) is not an {name}", v.name, v.kind()),
            ));
        }
        if !(1..=max).contains(&order) {
            return Err(self.error(
                call,
                format_args!(
                    "variable \"{}\": order {order} is not in 1..={max}{source}",
                    v.name
                ),
            ));
        }
        Ok(v)
    }
}
