//! The C boundary: the only `unsafe` code of the crate. Each exported `fmi2*` function (written
//! once, in [`export_fmu!`](crate::export_fmu)) delegates to one generic function here, which
//! checks every pointer, turns C arrays into slices, runs the safe [`Instance`] method inside
//! `catch_unwind` (a panic never crosses the boundary: it is logged and the instance becomes
//! fatal) and returns the status. An `fmi2FMUstate` is a boxed [`Snapshot`] behind a tag derived
//! from the model's GUID, so that a freed state, an instance or another FMU's state passed as one
//! is refused with a logged error.

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::fmi::description::ValueRef;
use crate::fmi::fmu_state::Snapshot;
use crate::fmi::instance::Instance;
use crate::fmi::logging::{Sink, Status};
use crate::fmi::model::Model;
use crate::fmi::state_machine::Call;

pub type Component = *mut c_void;
pub type FmuState = *mut c_void;
pub type Boolean = c_int;
pub type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<LoggerFn>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

pub const TYPES_PLATFORM: &CStr = c"default";
pub const VERSION: &CStr = c"2.0";
const CO_SIMULATION: c_int = 1;
const ERROR: c_int = Status::Error as c_int;
/// Marks a live instance; cleared when it is freed.
const MAGIC: u64 = 0x5346_4a52_4d2d_4649;

/// The master's logger callback.
struct CLogger {
    logger: LoggerFn,
    environment: *mut c_void,
    instance_name: CString,
}

// SAFETY: FMI 2.0 lets an instance be used from any one thread at a time; the master's
// environment pointer travels with the instance it was given for.
unsafe impl Send for CLogger {}

fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap_or_default()
}

impl Sink for CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        // The message is the format string: escape '%' so that formatting loggers print it as is.
        let message = c_text(&message.replace('%', "%%"));
        let category = c_text(category);
        // SAFETY: the logger is the master's callback, the strings live until it returns.
        unsafe {
            (self.logger)(
                self.environment,
                self.instance_name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

#[repr(C)]
struct Handle<M: Model> {
    magic: u64,
    instance: Instance<M>,
}

/// The instance behind `c`, if `c` is a live instance of this model.
///
/// # Safety
/// `c` is NULL or a pointer the master got from `fmi2Instantiate` of this library.
unsafe fn instance<'a, M: Model>(c: Component) -> Option<&'a mut Instance<M>> {
    let handle = c.cast::<Handle<M>>();
    if handle.is_null() || !handle.is_aligned() {
        return None;
    }
    // SAFETY: non-null and aligned; by the contract above it points at a `Handle<M>`, whose
    // magic tells a freed instance from a live one.
    unsafe { ((*handle).magic == MAGIC).then(|| &mut (*handle).instance) }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("unknown panic")
}

/// Runs `f` on the instance behind `c`, catching panics. NULL or a foreign pointer: `Error`.
///
/// # Safety
/// As [`instance`].
pub unsafe fn with<M: Model>(
    c: Component,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> c_int {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return ERROR;
    };
    let ptr: *mut Instance<M> = inst;
    // SAFETY: `ptr` is the live instance; the closure's borrow ends before the handler's.
    match catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *ptr }))) {
        Ok(status) => status as c_int,
        Err(payload) => {
            let inst = unsafe { &mut *ptr };
            inst.set_fatal();
            let text = format!(
                "{}: internal error ({}); the instance is unusable",
                call.name(),
                panic_text(&*payload)
            );
            let _ = catch_unwind(AssertUnwindSafe(|| inst.log(Status::Fatal, &text)));
            Status::Fatal as c_int
        }
    }
}

/// A C array as a slice; `Err` (logged) when it is NULL with `n > 0` or impossibly long.
///
/// # Safety
/// `p` is NULL or points at `n` readable values of `T`.
unsafe fn slice<'a, T, M: Model>(
    inst: &Instance<M>,
    call: Call,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() || !p.is_aligned() || n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(inst.error(
            call,
            format_args!("argument {what} is NULL, misaligned or too long (n = {n})"),
        ));
    }
    // SAFETY: checked non-null and aligned; the master guarantees `n` values.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// # Safety
/// As [`slice`], writable.
unsafe fn slice_mut<'a, T, M: Model>(
    inst: &Instance<M>,
    call: Call,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    // SAFETY: forwarded contract.
    unsafe { slice(inst, call, what, p.cast_const(), n) }.map(|s| {
        // SAFETY: the same memory, writable by the contract.
        unsafe { std::slice::from_raw_parts_mut(s.as_ptr().cast_mut(), s.len()) }
    })
}

/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn text<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: by the contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Pointers are NULL or valid as the standard describes.
pub unsafe fn instantiate<M: Model>(
    name: *const c_char,
    kind: c_int,
    guid: *const c_char,
    functions: *const CallbackFunctions,
    logging_on: Boolean,
) -> Component {
    // SAFETY: `functions` is NULL or the master's callback struct.
    let Some(functions) = (unsafe { functions.as_ref() }) else {
        return std::ptr::null_mut();
    };
    let Some(logger) = functions.logger else {
        return std::ptr::null_mut();
    };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or NUL-terminated strings.
        let (name_text, guid_text) = unsafe { (text(name), text(guid)) };
        let sink = CLogger {
            logger,
            environment: functions.component_environment,
            instance_name: c_text(name_text.unwrap_or("?")),
        };
        let fail = |sink: &dyn Sink, why: &str| {
            sink.log(Status::Error, "logStatusError", why);
            std::ptr::null_mut()
        };
        let Some(name) = name_text else {
            return fail(&sink, "fmi2Instantiate: instanceName is NULL or not UTF-8");
        };
        let Some(guid) = guid_text else {
            return fail(&sink, "fmi2Instantiate: fmuGUID is NULL or not UTF-8");
        };
        match Instance::<M>::instantiate(
            name,
            guid,
            kind == CO_SIMULATION,
            logging_on != 0,
            Box::new(sink),
        ) {
            Ok(instance) => Box::into_raw(Box::new(Handle {
                magic: MAGIC,
                instance,
            }))
            .cast::<c_void>(),
            Err((sink, why)) => fail(&*sink, &why),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: NULL and foreign pointers are ignored.
///
/// # Safety
/// As [`instance`].
pub unsafe fn free_instance<M: Model>(c: Component) {
    // SAFETY: forwarded contract.
    if unsafe { instance::<M>(c) }.is_none() {
        return;
    }
    let handle = c.cast::<Handle<M>>();
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a live handle made by `Box::into_raw` in `instantiate`; clear the magic first
        // so that a second free of the same pointer is recognised (as long as it is not reused).
        unsafe {
            (*handle).magic = 0;
            drop(Box::from_raw(handle));
        }
    }));
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn set_debug_logging<M: Model>(
    c: Component,
    on: Boolean,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    let call = Call::SetDebugLogging;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let raw = match slice(inst, call, "categories[]", categories, n) {
                Ok(raw) => raw,
                Err(s) => return s,
            };
            let mut names = Vec::with_capacity(raw.len());
            for (i, p) in raw.iter().enumerate() {
                match text(*p) {
                    Some(name) => names.push(name),
                    None => {
                        return inst
                            .error(call, format_args!("categories[{i}] is NULL or not UTF-8"));
                    }
                }
            }
            inst.set_debug_logging(on != 0, &names)
        })
    }
}

/// # Safety
/// As [`instance`].
pub unsafe fn setup_experiment<M: Model>(
    c: Component,
    start: f64,
    stop_defined: Boolean,
    stop: f64,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, Call::SetupExperiment, |inst| {
            inst.trace(Call::SetupExperiment, || {
                format!("startTime={start}, stopTime={stop}, defined={stop_defined}")
            });
            inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
        })
    }
}

/// A call without arguments: `fmi2EnterInitializationMode`, `fmi2Terminate`, ...
///
/// # Safety
/// As [`instance`].
pub unsafe fn simple<M: Model>(c: Component, call: Call) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, String::new);
            match call {
                Call::EnterInitializationMode => inst.enter_initialization_mode(),
                Call::ExitInitializationMode => inst.exit_initialization_mode(),
                Call::Terminate => inst.terminate(),
                Call::Reset => inst.reset(),
                Call::CancelStep => {
                    inst.unsupported(call, "no step is in progress: fmi2DoStep is synchronous")
                }
                _ => inst.unsupported(call, "not a call without arguments"),
            }
        })
    }
}

/// `fmi2GetReal`, `fmi2GetInteger`.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn get<M: Model, T: crate::fmi::instance::Scalar>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    out: *mut T,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let (vrs, out) = match (
                slice(inst, call, "vr[]", vr, n),
                slice_mut(inst, call, "value[]", out, n),
            ) {
                (Ok(v), Ok(o)) => (v, o),
                (Err(s), _) | (_, Err(s)) => return s,
            };
            inst.get_with(call, vrs, |i, x| out[i] = x)
        })
    }
}

/// `fmi2SetReal`, `fmi2SetInteger`.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn set<M: Model, T: crate::fmi::instance::Scalar>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    values: *const T,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let (vrs, values) = match (
                slice(inst, call, "vr[]", vr, n),
                slice(inst, call, "value[]", values, n),
            ) {
                (Ok(v), Ok(x)) => (v, x),
                (Err(s), _) | (_, Err(s)) => return s,
            };
            inst.set_with(call, vrs, |i| values[i])
        })
    }
}

/// `fmi2GetBoolean` (fmi2Boolean is a C int).
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn get_boolean<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    out: *mut Boolean,
) -> c_int {
    let call = Call::GetBoolean;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let (vrs, out) = match (
                slice(inst, call, "vr[]", vr, n),
                slice_mut(inst, call, "value[]", out, n),
            ) {
                (Ok(v), Ok(o)) => (v, o),
                (Err(s), _) | (_, Err(s)) => return s,
            };
            inst.get_with(call, vrs, |i, x: bool| out[i] = Boolean::from(x))
        })
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn set_boolean<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    values: *const Boolean,
) -> c_int {
    let call = Call::SetBoolean;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let (vrs, values) = match (
                slice(inst, call, "vr[]", vr, n),
                slice(inst, call, "value[]", values, n),
            ) {
                (Ok(v), Ok(x)) => (v, x),
                (Err(s), _) | (_, Err(s)) => return s,
            };
            inst.set_with(call, vrs, |i| values[i] != 0)
        })
    }
}

/// `fmi2GetString`, `fmi2SetString`: the models have no String variables.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn string_access<M: Model>(
    c: Component,
    call: Call,
    vr: *const ValueRef,
    n: usize,
    values: *const c_void,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let vrs = match slice(inst, call, "vr[]", vr, n) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if n > 0 && values.is_null() {
                return inst.error(call, "argument value[] is NULL");
            }
            inst.string_access(call, vrs)
        })
    }
}

/// `fmi2SetRealInputDerivatives`.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn set_input_derivatives<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    order: *const c_int,
    values: *const f64,
) -> c_int {
    let call = Call::SetRealInputDerivatives;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let args = (
                slice(inst, call, "vr[]", vr, n),
                slice(inst, call, "order[]", order, n),
                slice(inst, call, "value[]", values, n),
            );
            match args {
                (Ok(v), Ok(o), Ok(x)) => inst.set_real_input_derivatives(v, o, x),
                (Err(s), _, _) | (_, Err(s), _) | (_, _, Err(s)) => s,
            }
        })
    }
}

/// `fmi2GetRealOutputDerivatives`.
///
/// # Safety
/// As [`instance`] and [`slice`].
pub unsafe fn get_output_derivatives<M: Model>(
    c: Component,
    vr: *const ValueRef,
    n: usize,
    order: *const c_int,
    out: *mut f64,
) -> c_int {
    let call = Call::GetRealOutputDerivatives;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let args = (
                slice(inst, call, "vr[]", vr, n),
                slice(inst, call, "order[]", order, n),
                slice_mut(inst, call, "value[]", out, n),
            );
            match args {
                (Ok(v), Ok(o), Ok(x)) => inst.get_real_output_derivatives(v, o, x),
                (Err(s), _, _) | (_, Err(s), _) | (_, _, Err(s)) => s,
            }
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// As [`instance`].
pub unsafe fn do_step<M: Model>(c: Component, t: f64, h: f64) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, Call::DoStep, |inst| {
            inst.trace(Call::DoStep, || {
                format!("currentCommunicationPoint={t}, communicationStepSize={h}")
            });
            inst.do_step(t, h)
        })
    }
}

/// `fmi2GetDirectionalDerivative`: declared false in the XML, refused.
///
/// # Safety
/// As [`instance`].
pub unsafe fn unsupported<M: Model>(c: Component, call: Call) -> c_int {
    let why = match call {
        Call::GetDirectionalDerivative => "not provided (providesDirectionalDerivative = false)",
        _ => "not provided by this FMU",
    };
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, call, |inst| inst.unsupported(call, why)) }
}

/// What an `FmuState` points at: a snapshot behind a tag that tells a live state of this model
/// from a freed one, an instance, or another FMU's state.
#[repr(C)]
struct StateBox<M: Model> {
    magic: u64,
    snapshot: Snapshot<M>,
}

/// The tag of a live FMU state of model `M`: derived from its GUID (FNV-1a), so that another
/// model's state (another FMU in the same process) is refused. Even, so never the instances'
/// `MAGIC` (odd), and never 0 (a freed state).
fn state_magic<M: Model>() -> u64 {
    let hash = M::INFO.guid.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    (hash << 1) | 2
}

/// The live state behind `s`, if `s` is one of this model.
///
/// # Safety
/// `s` is NULL or a pointer the master got from `fmi2GetFMUstate` or `fmi2DeSerializeFMUstate`
/// of this library, freed or not.
unsafe fn state_box<'a, M: Model>(s: FmuState) -> Option<&'a mut StateBox<M>> {
    let b = s.cast::<StateBox<M>>();
    if b.is_null() || !b.is_aligned() {
        return None;
    }
    // SAFETY: non-null and aligned; by the contract it points at a `StateBox<M>`, whose magic
    // tells a live state from a freed one.
    unsafe { ((*b).magic == state_magic::<M>()).then(|| &mut *b) }
}

/// The snapshot behind the argument `s`, or a logged `Error`.
///
/// # Safety
/// As [`state_box`].
unsafe fn snapshot_arg<'a, M: Model>(
    inst: &Instance<M>,
    call: Call,
    s: FmuState,
) -> Result<&'a mut Snapshot<M>, Status> {
    if s.is_null() {
        return Err(inst.error(call, "argument FMUstate is NULL"));
    }
    // SAFETY: forwarded contract.
    match unsafe { state_box::<M>(s) } {
        Some(b) => Ok(&mut b.snapshot),
        None => Err(inst.error(call, not_a_state::<M>(s))),
    }
}

fn not_a_state<M: Model>(s: FmuState) -> String {
    format!(
        "FMUstate {s:p} is not a live FMU state of {} (freed, misaligned, or not from this FMU)",
        M::INFO.model_identifier
    )
}

/// The argument `FMUstate*` of get, free and deserialize: the slot, and the live state `*slot`
/// points at unless it is NULL; a logged `Error` for a NULL slot or a `*slot` that is not a live
/// state of this model.
///
/// # Safety
/// `slot` is NULL or writable; `*slot` as [`state_box`].
unsafe fn state_slot<'a, M: Model>(
    inst: &Instance<M>,
    call: Call,
    slot: *mut FmuState,
) -> Result<(&'a mut FmuState, Option<&'a mut StateBox<M>>), Status> {
    if slot.is_null() || !slot.is_aligned() {
        return Err(inst.error(call, "argument FMUstate* is NULL or misaligned"));
    }
    // SAFETY: non-null, aligned and writable by the contract.
    let slot = unsafe { &mut *slot };
    if slot.is_null() {
        return Ok((slot, None));
    }
    // SAFETY: forwarded contract.
    match unsafe { state_box::<M>(*slot) } {
        Some(b) => Ok((slot, Some(b))),
        None => Err(inst.error(call, format_args!("*{}", not_a_state::<M>(*slot)))),
    }
}

/// Puts `snapshot` in the live state `existing` if there is one, else in a new one at `*slot`.
fn store<M: Model>(slot: &mut FmuState, existing: Option<&mut StateBox<M>>, snapshot: Snapshot<M>) {
    match existing {
        Some(b) => b.snapshot = snapshot,
        None => {
            let b = Box::new(StateBox {
                magic: state_magic::<M>(),
                snapshot,
            });
            *slot = Box::into_raw(b).cast::<c_void>();
        }
    }
}

/// `fmi2GetFMUstate`: a new state, or `*state` overwritten when it is a live state of this model.
///
/// # Safety
/// As [`instance`] and [`state_slot`].
pub unsafe fn get_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    let call = Call::GetFmuState;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, || format!("FMUstate*={state:p}"));
            let (slot, existing) = match state_slot(inst, call, state) {
                Ok(s) => s,
                Err(s) => return s,
            };
            match inst.get_fmu_state() {
                Ok(snapshot) => {
                    store(slot, existing, snapshot);
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// As [`instance`] and [`state_box`].
pub unsafe fn set_fmu_state<M: Model>(c: Component, state: FmuState) -> c_int {
    let call = Call::SetFmuState;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, || format!("FMUstate={state:p}"));
            match snapshot_arg(inst, call, state) {
                Ok(snapshot) => inst.set_fmu_state(snapshot),
                Err(s) => s,
            }
        })
    }
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to NULL; a NULL `*state` is ignored.
///
/// # Safety
/// As [`instance`] and [`state_slot`].
pub unsafe fn free_fmu_state<M: Model>(c: Component, state: *mut FmuState) -> c_int {
    let call = Call::FreeFmuState;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, || format!("FMUstate*={state:p}"));
            let (slot, existing) = match state_slot::<M>(inst, call, state) {
                Ok(s) => s,
                Err(s) => return s,
            };
            let status = inst.free_fmu_state();
            if status != Status::Ok {
                return status;
            }
            if let Some(b) = existing {
                // Clear the tag first, so that a second free of the same pointer is recognised
                // (as long as the memory is not reused).
                b.magic = 0;
                // SAFETY: a live state made by `Box::into_raw` in `store`, not used after this.
                drop(Box::from_raw((*slot).cast::<StateBox<M>>()));
                *slot = std::ptr::null_mut();
            }
            Status::Ok
        })
    }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// As [`instance`] and [`state_box`]; `size` NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> c_int {
    let call = Call::SerializedFmuStateSize;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, || format!("FMUstate={state:p}"));
            if size.is_null() || !size.is_aligned() {
                return inst.error(call, "argument size is NULL or misaligned");
            }
            let snapshot = match snapshot_arg(inst, call, state) {
                Ok(s) => s,
                Err(s) => return s,
            };
            match inst.serialized_fmu_state_size(snapshot) {
                Ok(n) => {
                    *size = n;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// As [`instance`], [`state_box`] and [`slice`] (`bytes` writable).
pub unsafe fn serialize_fmu_state<M: Model>(
    c: Component,
    state: FmuState,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    let call = Call::SerializeFmuState;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, || format!("FMUstate={state:p}, size={size}"));
            let args = (
                snapshot_arg(inst, call, state),
                slice_mut(inst, call, "serializedState[]", bytes.cast::<u8>(), size),
            );
            match args {
                (Ok(snapshot), Ok(out)) => inst.serialize_fmu_state(snapshot, out),
                (Err(s), _) | (_, Err(s)) => s,
            }
        })
    }
}

/// `fmi2DeSerializeFMUstate`: a new state, or `*state` overwritten when it is a live state of
/// this model; nothing changes when the bytes are refused.
///
/// # Safety
/// As [`instance`], [`slice`] and [`state_slot`].
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut FmuState,
) -> c_int {
    let call = Call::DeSerializeFmuState;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            inst.trace(call, || format!("size={size}, FMUstate*={state:p}"));
            let bytes = match slice(inst, call, "serializedState[]", bytes.cast::<u8>(), size) {
                Ok(b) => b,
                Err(s) => return s,
            };
            let (slot, existing) = match state_slot(inst, call, state) {
                Ok(s) => s,
                Err(s) => return s,
            };
            match inst.deserialize_fmu_state(bytes) {
                Ok(snapshot) => {
                    store(slot, existing, snapshot);
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetRealStatus`.
///
/// # Safety
/// As [`instance`]; `value` NULL or writable.
pub unsafe fn real_status<M: Model>(c: Component, kind: c_int, value: *mut f64) -> c_int {
    let call = Call::GetRealStatus;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let Some(value) = value.as_mut() else {
                return inst.error(call, "argument value is NULL");
            };
            match inst.status_real(call, kind) {
                Ok(x) => {
                    *value = x;
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetBooleanStatus`.
///
/// # Safety
/// As [`instance`]; `value` NULL or writable.
pub unsafe fn boolean_status<M: Model>(c: Component, kind: c_int, value: *mut Boolean) -> c_int {
    let call = Call::GetBooleanStatus;
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            let Some(value) = value.as_mut() else {
                return inst.error(call, "argument value is NULL");
            };
            match inst.status_boolean(call, kind) {
                Ok(x) => {
                    *value = Boolean::from(x);
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi2GetStatus`, `fmi2GetIntegerStatus`, `fmi2GetStringStatus`.
///
/// # Safety
/// As [`instance`]; `value` NULL or writable.
pub unsafe fn other_status<M: Model>(
    c: Component,
    call: Call,
    kind: c_int,
    value: *mut c_void,
) -> c_int {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, call, |inst| {
            if value.is_null() {
                return inst.error(call, "argument value is NULL");
            }
            inst.status_none(call, kind)
        })
    }
}

/// Exports the complete FMI 2.0 co-simulation C API for one model type. Use it once, in the
/// FMU's `cdylib` crate: `sfjrm::export_fmu!(sfjrm::models::plant::FlexibleJointPlant);`
#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        use ::std::ffi::{c_char, c_int, c_void};
        use $crate::fmi::description::ValueRef;
        use $crate::fmi::ffi::{self, Boolean, CallbackFunctions, Component, FmuState};
        use $crate::fmi::state_machine::Call;

        type Model = $model;

        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
            ffi::TYPES_PLATFORM.as_ptr()
        }
        #[unsafe(no_mangle)]
        pub extern "C" fn fmi2GetVersion() -> *const c_char {
            ffi::VERSION.as_ptr()
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: Component,
            on: Boolean,
            n: usize,
            cats: *const *const c_char,
        ) -> c_int {
            unsafe { ffi::set_debug_logging::<Model>(c, on, n, cats) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Instantiate(
            name: *const c_char,
            kind: c_int,
            guid: *const c_char,
            _resources: *const c_char,
            functions: *const CallbackFunctions,
            _visible: Boolean,
            logging_on: Boolean,
        ) -> Component {
            unsafe { ffi::instantiate::<Model>(name, kind, guid, functions, logging_on) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
            unsafe { ffi::free_instance::<Model>(c) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: Component,
            _tol_defined: Boolean,
            _tol: f64,
            start: f64,
            stop_defined: Boolean,
            stop: f64,
        ) -> c_int {
            unsafe { ffi::setup_experiment::<Model>(c, start, stop_defined, stop) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> c_int {
            unsafe { ffi::simple::<Model>(c, Call::EnterInitializationMode) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> c_int {
            unsafe { ffi::simple::<Model>(c, Call::ExitInitializationMode) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Terminate(c: Component) -> c_int {
            unsafe { ffi::simple::<Model>(c, Call::Terminate) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2Reset(c: Component) -> c_int {
            unsafe { ffi::simple::<Model>(c, Call::Reset) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetReal(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *mut f64,
        ) -> c_int {
            unsafe { ffi::get::<Model, f64>(c, Call::GetReal, vr, n, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *mut c_int,
        ) -> c_int {
            unsafe { ffi::get::<Model, i32>(c, Call::GetInteger, vr, n, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *mut Boolean,
        ) -> c_int {
            unsafe { ffi::get_boolean::<Model>(c, vr, n, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetString(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *mut *const c_char,
        ) -> c_int {
            unsafe {
                ffi::string_access::<Model>(c, Call::GetString, vr, n, value.cast::<c_void>())
            }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetReal(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *const f64,
        ) -> c_int {
            unsafe { ffi::set::<Model, f64>(c, Call::SetReal, vr, n, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *const c_int,
        ) -> c_int {
            unsafe { ffi::set::<Model, i32>(c, Call::SetInteger, vr, n, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *const Boolean,
        ) -> c_int {
            unsafe { ffi::set_boolean::<Model>(c, vr, n, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetString(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            value: *const *const c_char,
        ) -> c_int {
            unsafe {
                ffi::string_access::<Model>(c, Call::SetString, vr, n, value.cast::<c_void>())
            }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut FmuState) -> c_int {
            unsafe { ffi::get_fmu_state::<Model>(c, state) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: FmuState) -> c_int {
            unsafe { ffi::set_fmu_state::<Model>(c, state) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut FmuState) -> c_int {
            unsafe { ffi::free_fmu_state::<Model>(c, state) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: Component,
            state: FmuState,
            size: *mut usize,
        ) -> c_int {
            unsafe { ffi::serialized_fmu_state_size::<Model>(c, state, size) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: Component,
            state: FmuState,
            bytes: *mut c_char,
            size: usize,
        ) -> c_int {
            unsafe { ffi::serialize_fmu_state::<Model>(c, state, bytes, size) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: Component,
            bytes: *const c_char,
            size: usize,
            state: *mut FmuState,
        ) -> c_int {
            unsafe { ffi::deserialize_fmu_state::<Model>(c, bytes, size, state) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: Component,
            _unknowns: *const ValueRef,
            _n_unknowns: usize,
            _knowns: *const ValueRef,
            _n_knowns: usize,
            _dv_known: *const f64,
            _dv_unknown: *mut f64,
        ) -> c_int {
            unsafe { ffi::unsupported::<Model>(c, Call::GetDirectionalDerivative) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            order: *const c_int,
            value: *const f64,
        ) -> c_int {
            unsafe { ffi::set_input_derivatives::<Model>(c, vr, n, order, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: Component,
            vr: *const ValueRef,
            n: usize,
            order: *const c_int,
            value: *mut f64,
        ) -> c_int {
            unsafe { ffi::get_output_derivatives::<Model>(c, vr, n, order, value) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: Component,
            t: f64,
            h: f64,
            _no_set_prior: Boolean,
        ) -> c_int {
            unsafe { ffi::do_step::<Model>(c, t, h) }
        }
        /// # Safety
        /// `c` NULL or from `fmi2Instantiate`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> c_int {
            unsafe { ffi::simple::<Model>(c, Call::CancelStep) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: Component,
            kind: c_int,
            value: *mut c_int,
        ) -> c_int {
            unsafe { ffi::other_status::<Model>(c, Call::GetStatus, kind, value.cast::<c_void>()) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: Component,
            kind: c_int,
            value: *mut f64,
        ) -> c_int {
            unsafe { ffi::real_status::<Model>(c, kind, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: Component,
            kind: c_int,
            value: *mut c_int,
        ) -> c_int {
            unsafe {
                ffi::other_status::<Model>(c, Call::GetIntegerStatus, kind, value.cast::<c_void>())
            }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: Component,
            kind: c_int,
            value: *mut Boolean,
        ) -> c_int {
            unsafe { ffi::boolean_status::<Model>(c, kind, value) }
        }
        /// # Safety
        /// Pointers as the FMI 2.0 standard describes; checked where possible.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: Component,
            kind: c_int,
            value: *mut *const c_char,
        ) -> c_int {
            unsafe {
                ffi::other_status::<Model>(c, Call::GetStringStatus, kind, value.cast::<c_void>())
            }
        }
    };
}
