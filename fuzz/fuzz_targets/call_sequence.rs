//! Sequences of FMI 2.0 or FMI 3.0 calls (co-simulation and model exchange) decoded from the
//! input, on one instance of the plant, the controller or the encoder, through the generic C API
//! the exported functions call (`sfjrm::fmi::ffi::fmi2::api::fmi2*::<M>`,
//! `sfjrm::fmi::ffi::fmi3::api::fmi3*::<M>`): an FMI 2.0 instance only ever gets `fmi2*` functions,
//! an FMI 3.0 instance only `fmi3*` ones.
//!
//! Input: a selector byte (bit 0: plant or controller; bit 7: the encoder instead; bit 1:
//! co-simulation or model exchange; bit 2: logging on; bit 3: FMI 3.0, the instance made by
//! `fmi3Instantiate...` and every operation through the `fmi3*` functions: `fmi3EnterInitializationMode`
//! for the experiment, `nValues` other than `nValueReferences` now and then, `fmi3DoStep`'s and
//! `fmi3UpdateDiscreteStates`'s outputs NULL now and then, the numbers of states and indicators,
//! the functions for what the FMUs do not have, instantiating without a logger), then operations, each an opcode byte followed by the bytes its arguments
//! take (see [`Reader`]): lifecycle calls, getters and setters of any value reference with
//! special or raw values, steps, times, continuous states of any length, NULL arrays and
//! pointers, FMU states got, set, freed, serialized, damaged and deserialized, calls on a NULL
//! instance, and instantiating again (either interface).
//!
//! Invariants, per call: a status in 0..=4, never Fatal; a NULL instance gives Error; a function
//! of the other interface gives Error; a call that returns Error leaves the serialized FMU state
//! byte-identical, except a failing `fmi2DoStep`, which may only enter the error state (where a
//! valid `fmi2DoStep` is refused and the getters work); `fmi2SetTime` never accepts a
//! non-finite time or one before the last accepted time; `fmi2SetContinuousStates` never a
//! non-finite value or a count other than the model's; accepted serialized bytes deserialize
//! into a state that serializes to the same bytes. FMI 3.0: an accepted `fmi3DoStep` returns no
//! event, no termination, no early return and `lastSuccessfulTime` = t + h; a `nValues` other than
//! `nValueReferences` and the functions the FMUs do not have give Error.

#![no_main]
#![feature(c_variadic)]

mod common;

use std::ffi::{c_char, c_int};
use std::ptr::{null, null_mut};

use common::*;
use libfuzzer_sys::fuzz_target;
use sfjrm::fmi::Model;
use sfjrm::fmi::ffi::fmi2::EventInfo;
use sfjrm::fmi::ffi::fmi2::api::*;
use sfjrm::fmi::ffi::fmi3::Boolean3;
use sfjrm::fmi::ffi::fmi3::api::*;
use sfjrm::fmi::ffi::{Component, FmuState};
use sfjrm::fmi::instance::TIME_TOLERANCE;
use sfjrm::fmi::state_machine::{Call, Interface, Unsupported};

const MAX_OPS: usize = 64;

fuzz_target!(|data: &[u8]| {
    let mut r = Reader { data, pos: 0 };
    let selector = r.byte();
    if selector & 0x80 != 0 {
        Run::<Sensor>::new(selector).go(&mut r);
    } else if selector & 1 == 0 {
        Run::<Plant>::new(selector).go(&mut r);
    } else {
        Run::<Controller>::new(selector).go(&mut r);
    }
});

fn interface(kind: c_int) -> Interface {
    if kind == ME {
        Interface::ModelExchange
    } else {
        Interface::CoSimulation
    }
}

/// The serialized state taken before a call that returned Error (for "changes nothing"); the
/// snapshot freed either way.
fn before_bytes<M: Model>(
    api: &Api<M>,
    c: Component,
    before: Option<FmuState>,
    status: c_int,
) -> Option<Vec<u8>> {
    before
        .map(|mut s| {
            let bytes = if status == ERROR {
                api.serialize(c, s)
            } else {
                None
            };
            api.free_state(c, &mut s);
            bytes
        })
        .flatten()
}

/// Methods of [`Run`], one a line: `fn name(FMI 2.0 type, FMI 3.0 type) => fmi3Get, fmi3Set |
/// fmi2Get, fmi2Set; [get call, set call];`, each calling the getter (`get`) or the setter of one
/// type of the instance's standard: `(status, call)`. FMI 3.0 gets `nValues` (a count other than
/// `nValueReferences` must be refused).
macro_rules! get_or_set {
    ($(
        fn $name:ident($t2:ty, $t3:ty) => $get3:ident, $set3:ident | $get2:ident, $set2:ident;
            $calls:expr;
    )*) => {
        $(
            /// # Safety
            /// `vr` and the values (FMI 2.0: `values.0`, FMI 3.0: `values.1`) are NULL or live
            /// arrays at least as long as the counts passed.
            unsafe fn $name(
                &self,
                get: bool,
                vr: *const u32,
                n: usize,
                values: (*mut $t2, *mut $t3),
                n_values: usize,
            ) -> (c_int, Call) {
                let c = self.c;
                // SAFETY: by the contract.
                let st = unsafe {
                    match (self.api.fmi3, get) {
                        (true, true) => $get3::<M>(c, vr, n, values.1, n_values),
                        (true, false) => $set3::<M>(c, vr, n, values.1, n_values),
                        (false, true) => $get2::<M>(c, vr, n, values.0),
                        (false, false) => $set2::<M>(c, vr, n, values.0),
                    }
                };
                if self.api.fmi3 {
                    self.expect_count(st, n, n_values);
                }
                (st, $calls[usize::from(!get)])
            }
        )*
    };
}

/// The input as arguments; past its end every read gives 0.
struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
}

/// Reals a master passes, special and ordinary; a tag byte >= their number reads 8 raw bytes.
const REALS: [f64; 20] = [
    0.0,
    1e-3,
    -1e-3,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e308,
    -0.0,
    5e-324,
    1e-2,
    0.5,
    1.0,
    -1.0,
    10.0,
    1e-4,
    2.0,
    0.1,
    -1e308,
    1e300,
    0.01,
];

impl Reader<'_> {
    fn done(&self) -> bool {
        self.pos >= self.data.len()
    }

    fn byte(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    fn real(&mut self) -> f64 {
        let tag = self.byte() as usize;
        if tag < REALS.len() * 8 {
            return REALS[tag % REALS.len()];
        }
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.byte();
        }
        f64::from_le_bytes(b)
    }

    fn flag(&mut self) -> bool {
        self.byte() & 1 == 1
    }

    /// Mostly false: a NULL pointer where the standard wants one.
    fn null(&mut self) -> bool {
        self.byte() & 7 == 7
    }

    /// The address of `x`, or NULL now and then ([`null`](Self::null)).
    fn ptr<T>(&mut self, x: &mut T) -> *mut T {
        if self.null() { null_mut() } else { x }
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.byte(), self.byte(), self.byte(), self.byte()])
    }
}

struct Run<M: Model> {
    api: Api<M>,
    c: Component,
    kind: c_int,
    logging: bool,
    /// Live FMU states of `c`.
    states: Vec<FmuState>,
    /// Serialized states (valid across instances of this model).
    blobs: Vec<Vec<u8>>,
    /// The time a well-behaved master would use next (co-simulation: the communication point).
    t: f64,
    /// The start time the instance holds; `None` when unknown (after an FMU state was set).
    start: Option<f64>,
    /// Model exchange: the last accepted time; `None` when unknown (after an FMU state was set).
    accepted: Option<f64>,
    vrs: Vec<u32>,
}

/// What a call did besides its status, for the invariants.
#[derive(Default)]
struct Expect {
    /// The call may change the instance when it returns Error (a failing `fmi2DoStep`).
    may_fail_into_error: bool,
    /// `fmi2SetTime(t)`.
    set_time: Option<f64>,
    /// `fmi2SetContinuousStates` with these values (`None`: NULL) and this count.
    set_states: Option<(Option<Vec<f64>>, usize)>,
}

impl<M: Model> Run<M> {
    fn new(selector: u8) -> Self {
        let fmi3 = selector & 8 != 0;
        // FMI 3.0: the `fmi3*` functions, for every operation
        let api = Api::<M>::new(fmi3);
        let kind = if selector & 2 == 0 { CS } else { ME };
        let logging = selector & 4 != 0;
        let mut vrs: Vec<u32> = M::INFO.variables.iter().map(|v| v.vr).collect();
        if fmi3 {
            // `time` and the event indicators' variables (value references 1000 ...)
            vrs.extend((0..=M::INFO.event_indicators as u32).map(|k| 1000 + k));
        }
        vrs.extend([vrs.iter().max().copied().unwrap_or(0) + 1, u32::MAX]);
        let c = if fmi3 {
            api.instantiate3(c"fuzzed", interface(kind), &api.token, logging, true)
        } else {
            api.instantiate(c"fuzzed", kind, &api.guid, logging)
        };
        assert!(
            !c.is_null(),
            "instantiation with valid arguments returned NULL"
        );
        Run {
            api,
            c,
            kind,
            logging,
            states: Vec::new(),
            blobs: Vec::new(),
            t: 0.0,
            start: Some(0.0),
            accepted: Some(0.0),
            vrs,
        }
    }

    fn go(mut self, r: &mut Reader) {
        for _ in 0..MAX_OPS {
            if r.done() {
                break;
            }
            self.op(r);
        }
        self.free_all();
    }

    fn free_all(&mut self) {
        for mut s in std::mem::take(&mut self.states) {
            self.api.free_state(self.c, &mut s);
        }
        self.api.free_instance(self.c);
        self.c = null_mut();
    }

    fn vr(&mut self, r: &mut Reader) -> u32 {
        let b = r.byte() as usize;
        if b == 255 {
            return r.u32();
        }
        self.vrs[b % self.vrs.len()]
    }

    /// Length of a vector argument: the model's nx or ni, or another.
    fn length(&self, r: &mut Reader, model: usize) -> usize {
        match r.byte() % 8 {
            0..=3 => model,
            4 => 0,
            5 => model + 1,
            6 => model.saturating_sub(1),
            _ => r.byte() as usize % 12,
        }
    }

    fn op(&mut self, r: &mut Reader) {
        let c = self.c;
        let fmi3 = self.api.fmi3;
        let code = r.byte() % 36;
        let mut expect = Expect::default();
        // the instance before the call (not for the two operations that do not use it)
        let before = if matches!(code, 33 | 34) {
            None
        } else {
            self.api.snapshot(c)
        };
        // SAFETY (every call below): arrays are live and at least as long as the count passed,
        // or NULL; FMU states are live states of this instance, NULL, or garbage the runtime
        // must refuse by its tag (never freed memory).
        let (status, call) = unsafe {
            match code {
                0 => {
                    let (start, stop_def, stop) = (r.real(), c_int::from(r.flag()), r.real());
                    let (st, call) = if fmi3 {
                        let st = fmi3EnterInitializationMode::<M>(
                            c,
                            0,
                            0.0,
                            start,
                            stop_def as u8,
                            stop,
                        );
                        (st, Call::EnterInitializationMode)
                    } else {
                        let st = fmi2SetupExperiment::<M>(c, 0, 0.0, start, stop_def, stop);
                        (st, Call::SetupExperiment)
                    };
                    if st == OK {
                        self.t = start;
                        self.start = Some(start);
                        self.accepted = Some(start);
                    }
                    (st, call)
                }
                1 if fmi3 => {
                    let st = fmi3EnterInitializationMode::<M>(c, 0, 0.0, 0.0, 0, 0.0);
                    if st == OK {
                        (self.t, self.start, self.accepted) = (0.0, Some(0.0), Some(0.0));
                    }
                    (st, Call::EnterInitializationMode)
                }
                1 => (
                    fmi2EnterInitializationMode::<M>(c),
                    Call::EnterInitializationMode,
                ),
                2 => {
                    let st = self.api.exit_initialization_mode(c);
                    if st == OK || st == WARNING {
                        self.t = self.start.unwrap_or(self.t);
                        self.accepted = self.start;
                    }
                    (st, Call::ExitInitializationMode)
                }
                3 => (self.api.terminate(c), Call::Terminate),
                4 => {
                    let st = self.api.reset(c);
                    if st == OK {
                        (self.t, self.start, self.accepted) = (0.0, Some(0.0), Some(0.0));
                    }
                    (st, Call::Reset)
                }
                5 | 6 => {
                    // fmi2GetReal / fmi2SetReal of up to 4 references
                    let n = (r.byte() % 5) as usize;
                    let vr: Vec<u32> = (0..n).map(|_| self.vr(r)).collect();
                    // room for one more value: FMI 3.0 passes nValues = n + 1 now and then
                    let mut vals: Vec<f64> = (0..=n).map(|_| r.real()).collect();
                    let n_values = self.n_values(r, n);
                    let (pv, px) = (
                        if r.null() { null() } else { vr.as_ptr() },
                        if r.null() {
                            null_mut()
                        } else {
                            vals.as_mut_ptr()
                        },
                    );
                    self.reals(code == 5, pv, n, (px, px), n_values)
                }
                7 | 8 => {
                    let vr = [self.vr(r)];
                    let mut v = [r.u32() as i32];
                    let p = v.as_mut_ptr();
                    self.int32s(code == 7, vr.as_ptr(), 1, (p, p), 1)
                }
                9 | 10 => {
                    let vr = [self.vr(r)];
                    let mut v = [c_int::from(r.byte()) - 1];
                    let mut b: [Boolean3; 1] = [v[0] as u8];
                    self.booleans(
                        code == 9,
                        vr.as_ptr(),
                        1,
                        (v.as_mut_ptr(), b.as_mut_ptr()),
                        1,
                    )
                }
                11 => {
                    // fmi2DoStep: at the current point mostly, a step of the table mostly
                    let t = match r.byte() % 4 {
                        0..=2 => self.t,
                        _ => r.real(),
                    };
                    let h = [1e-3, 1e-4, 1e-4, 1e-2][r.byte() as usize % 4];
                    let h = if r.byte() % 8 == 7 { r.real() } else { h };
                    expect.may_fail_into_error = true;
                    let st = if fmi3 {
                        self.step3(c, t, h, r.byte() % 16 == 15)
                    } else {
                        fmi2DoStep::<M>(c, t, h, 0)
                    };
                    if st == OK || st == WARNING {
                        self.t = t + h;
                    }
                    (st, Call::DoStep)
                }
                12 => {
                    let mut s: FmuState = null_mut();
                    let slot = if r.null() { None } else { Some(&mut s) };
                    let st = self.api.get_state_into(c, slot);
                    if st == OK && !s.is_null() {
                        self.states.push(s);
                    }
                    (st, Call::GetFmuState)
                }
                13 => {
                    let s = self.state(r);
                    let st = self.api.set_state(c, s);
                    if st == OK {
                        // the state's times: not tracked
                        (self.start, self.accepted) = (None, None);
                    }
                    (st, Call::SetFmuState)
                }
                14 => {
                    let i = r.byte() as usize;
                    if self.states.is_empty() || r.null() {
                        let mut s = self.garbage(r);
                        (self.api.free_state(c, &mut s), Call::FreeFmuState)
                    } else {
                        let k = i % self.states.len();
                        let mut s = self.states[k];
                        let st = self.api.free_state(c, &mut s);
                        if st == OK {
                            assert!(s.is_null(), "fmi2FreeFMUstate did not clear the slot");
                            self.states.swap_remove(k);
                        }
                        (st, Call::FreeFmuState)
                    }
                }
                15 => {
                    // size and serialize, with a buffer too small now and then
                    let s = self.state(r);
                    let mut size = 0usize;
                    let st = self.api.serialized_size(c, s, &mut size);
                    status_ok("fmi2SerializedFMUstateSize", st);
                    let short = (r.byte() % 4 == 3) as usize * (1 + r.byte() as usize);
                    let n = size.saturating_sub(short);
                    let mut buf = vec![0u8; n.max(1)];
                    let st = self.api.serialize_into(c, s, &mut buf[..n]);
                    if st == OK {
                        assert_eq!(
                            short, 0,
                            "fmi2SerializeFMUstate wrote into a buffer too small"
                        );
                        buf.truncate(n);
                        self.blobs.push(buf);
                    }
                    (st, Call::SerializeFmuState)
                }
                16 => {
                    // deserialize a blob as is, damaged, or the input's own bytes
                    let mut bytes = match (self.blobs.len(), r.byte() % 4) {
                        (0, _) | (_, 3) => {
                            let n = r.byte() as usize;
                            (0..n).map(|_| r.byte()).collect()
                        }
                        (k, _) => self.blobs[r.byte() as usize % k].clone(),
                    };
                    match r.byte() % 4 {
                        1 if !bytes.is_empty() => {
                            let p = r.byte() as usize * 7 % bytes.len();
                            bytes[p] ^= 1 << (r.byte() % 8);
                        }
                        2 => bytes.truncate(r.byte() as usize * 3),
                        _ => {}
                    }
                    let st = if r.null() {
                        // a NULL slot for the state
                        if fmi3 {
                            fmi3DeserializeFMUState::<M>(c, bytes.as_ptr(), bytes.len(), null_mut())
                        } else {
                            fmi2DeSerializeFMUstate::<M>(
                                c,
                                bytes.as_ptr().cast(),
                                bytes.len(),
                                null_mut(),
                            )
                        }
                    } else {
                        let mut s = null_mut();
                        let st = self.api.deserialize(c, &bytes, &mut s);
                        if st == OK {
                            assert!(!s.is_null(), "an accepted deserialization gave NULL");
                            let again = self
                                .api
                                .serialize(c, s)
                                .expect("an accepted state serializes");
                            assert_eq!(again, bytes, "accepted bytes re-serialize to other bytes");
                            self.states.push(s);
                        }
                        st
                    };
                    (st, Call::DeserializeFmuState)
                }
                17 => (self.api.enter_event_mode(c), Call::EnterEventMode),
                18 if fmi3 => {
                    let mut flags: [Boolean3; 5] = [7; 5];
                    let mut next = -1.0;
                    let p: [*mut Boolean3; 5] = std::array::from_fn(|k| r.ptr(&mut flags[k]));
                    let pt = r.ptr(&mut next);
                    let st = fmi3UpdateDiscreteStates::<M>(c, p[0], p[1], p[2], p[3], p[4], pt);
                    if st == OK {
                        assert!(
                            flags[..4] == [0; 4] && flags[4] <= 1,
                            "fmi3UpdateDiscreteStates: flags {flags:?}"
                        );
                    }
                    (st, Call::UpdateDiscreteStates)
                }
                18 => {
                    let mut info = EventInfo {
                        new_discrete_states_needed: 7,
                        terminate_simulation: 7,
                        nominals_of_continuous_states_changed: 7,
                        values_of_continuous_states_changed: 7,
                        next_event_time_defined: 7,
                        next_event_time: -1.0,
                    };
                    let p = r.ptr(&mut info);
                    (fmi2NewDiscreteStates::<M>(c, p), Call::UpdateDiscreteStates)
                }
                19 => (
                    self.api.enter_continuous_time_mode(c),
                    Call::EnterContinuousTimeMode,
                ),
                20 if fmi3 => {
                    let (mut e, mut s): (Boolean3, Boolean3) = (7, 7);
                    let (pe, ps) = (r.ptr(&mut e), r.ptr(&mut s));
                    let st = fmi3CompletedIntegratorStep::<M>(c, 0, pe, ps);
                    if st == OK {
                        assert!(e == 0 && s == 0, "fmi3CompletedIntegratorStep: ({e}, {s})");
                    }
                    (st, Call::CompletedIntegratorStep)
                }
                20 => {
                    let (mut e, mut s): (c_int, c_int) = (7, 7);
                    let (pe, ps) = (r.ptr(&mut e), r.ptr(&mut s));
                    let st = fmi2CompletedIntegratorStep::<M>(c, 0, pe, ps);
                    if st == OK {
                        assert!(
                            e == 0 && s == 0,
                            "fmi2CompletedIntegratorStep: a step event or terminate ({e}, {s})"
                        );
                    }
                    (st, Call::CompletedIntegratorStep)
                }
                21 => {
                    let t = match r.byte() % 6 {
                        0 => self.t,
                        1 | 2 => self.t + 1e-3,
                        3 => self.t - 1e-4,
                        4 => self.t + r.real(),
                        _ => r.real(),
                    };
                    expect.set_time = Some(t);
                    (self.api.set_time(c, t), Call::SetTime)
                }
                22 => {
                    let n = self.length(r, self.api.nx());
                    let x: Vec<f64> = (0..n.max(1))
                        .map(|_| {
                            if r.byte().is_multiple_of(4) {
                                r.real()
                            } else {
                                (r.byte() as f64 - 128.0) / 64.0
                            }
                        })
                        .collect();
                    let is_null = r.null();
                    expect.set_states = Some(((!is_null).then(|| x[..n].to_vec()), n));
                    let p = if is_null { null() } else { x.as_ptr() };
                    let st = if fmi3 {
                        fmi3SetContinuousStates::<M>(c, p, n)
                    } else {
                        fmi2SetContinuousStates::<M>(c, p, n)
                    };
                    (st, Call::SetContinuousStates)
                }
                23..=26 => {
                    let call = [
                        Call::GetContinuousStateDerivatives,
                        Call::GetEventIndicators,
                        Call::GetContinuousStates,
                        Call::GetNominalsOfContinuousStates,
                    ][code as usize - 23];
                    let model = if call == Call::GetEventIndicators {
                        self.api.ni()
                    } else {
                        self.api.nx()
                    };
                    let n = self.length(r, model);
                    let mut out = vec![0.0; n.max(1)];
                    let (p, n) = if r.null() {
                        (null_mut(), if r.flag() { usize::MAX } else { n })
                    } else {
                        (out.as_mut_ptr(), n)
                    };
                    let get: GetVector = match (fmi3, call) {
                        (true, Call::GetContinuousStateDerivatives) => {
                            fmi3GetContinuousStateDerivatives::<M>
                        }
                        (true, Call::GetEventIndicators) => fmi3GetEventIndicators::<M>,
                        (true, Call::GetContinuousStates) => fmi3GetContinuousStates::<M>,
                        (true, _) => fmi3GetNominalsOfContinuousStates::<M>,
                        (false, Call::GetContinuousStateDerivatives) => fmi2GetDerivatives::<M>,
                        (false, Call::GetEventIndicators) => fmi2GetEventIndicators::<M>,
                        (false, Call::GetContinuousStates) => fmi2GetContinuousStates::<M>,
                        (false, _) => fmi2GetNominalsOfContinuousStates::<M>,
                    };
                    (get(c, p, n), call)
                }
                27 if fmi3 => {
                    // no input derivatives in FMI 3.0: the numbers of states and indicators
                    let call = if r.flag() {
                        Call::GetNumberOfContinuousStates
                    } else {
                        Call::GetNumberOfEventIndicators
                    };
                    let mut n = usize::MAX;
                    let p = r.ptr(&mut n);
                    let (st, want) = if call == Call::GetNumberOfContinuousStates {
                        (fmi3GetNumberOfContinuousStates::<M>(c, p), self.api.nx())
                    } else {
                        (fmi3GetNumberOfEventIndicators::<M>(c, p), self.api.ni())
                    };
                    if st == OK {
                        assert_eq!(n, want, "{}", call.name_in(self.api.standard()));
                    }
                    (st, call)
                }
                28 if fmi3 => {
                    let vr = [self.vr(r), self.vr(r)];
                    let order = [c_int::from(r.byte() % 6) - 1; 2];
                    let mut v = [r.real(); 2];
                    let n_values = self.n_values(r, 1);
                    let st = fmi3GetOutputDerivatives::<M>(
                        c,
                        vr.as_ptr(),
                        1,
                        order.as_ptr(),
                        v.as_mut_ptr(),
                        n_values,
                    );
                    self.expect_count(st, 1, n_values);
                    (st, Call::GetOutputDerivatives)
                }
                27 | 28 => {
                    let vr = [self.vr(r)];
                    let order = [c_int::from(r.byte() % 6) - 1];
                    let mut v = [r.real()];
                    if code == 27 {
                        (
                            fmi2SetRealInputDerivatives::<M>(
                                c,
                                vr.as_ptr(),
                                1,
                                order.as_ptr(),
                                v.as_ptr(),
                            ),
                            Call::SetInputDerivatives,
                        )
                    } else {
                        (
                            fmi2GetRealOutputDerivatives::<M>(
                                c,
                                vr.as_ptr(),
                                1,
                                order.as_ptr(),
                                v.as_mut_ptr(),
                            ),
                            Call::GetOutputDerivatives,
                        )
                    }
                }
                29 => {
                    let cats: [&std::ffi::CStr; 5] = [
                        c"logAll",
                        c"logFmiCalls",
                        c"logStatusError",
                        c"nonsense",
                        c"",
                    ];
                    let pick = [cats[r.byte() as usize % 5].as_ptr()];
                    let on = c_int::from(r.flag() && self.logging);
                    let n = (r.byte() % 2) as usize;
                    let cats = if n == 0 { null() } else { pick.as_ptr() };
                    if fmi3 {
                        let st = fmi3SetDebugLogging::<M>(c, on as u8, n, cats);
                        return self.check(
                            Call::SetDebugLogging,
                            st,
                            before_bytes(&self.api, c, before, st),
                            expect,
                        );
                    }
                    (
                        fmi2SetDebugLogging::<M>(c, on, n, cats),
                        Call::SetDebugLogging,
                    )
                }
                30 | 32 if fmi3 => {
                    // what the FMUs do not have: Error in every state
                    let k = r.byte() as usize % 6;
                    let call = [
                        Call::Unsupported(Unsupported::fmi3GetFloat32),
                        Call::EnterStepMode,
                        Call::EnterConfigurationMode,
                        Call::ExitConfigurationMode,
                        Call::EvaluateDiscreteStates,
                        Call::GetAdjointDerivative,
                    ][k];
                    let (unknown, known) = ([self.api.output], [self.vrs[0]]);
                    let (seed, mut sensitivity, mut x) = ([1.0], [0.0], [0.0f32]);
                    let st = match k {
                        0 => fmi3GetFloat32::<M>(c, unknown.as_ptr(), 1, x.as_mut_ptr(), 1),
                        1 => fmi3EnterStepMode::<M>(c),
                        2 => fmi3EnterConfigurationMode::<M>(c),
                        3 => fmi3ExitConfigurationMode::<M>(c),
                        4 => fmi3EvaluateDiscreteStates::<M>(c),
                        _ => fmi3GetAdjointDerivative::<M>(
                            c,
                            unknown.as_ptr(),
                            1,
                            known.as_ptr(),
                            1,
                            seed.as_ptr(),
                            1,
                            sensitivity.as_mut_ptr(),
                            1,
                        ),
                    };
                    assert_eq!(
                        status_ok(call.name_in(self.api.standard()), st),
                        ERROR,
                        "{}",
                        call.name_in(self.api.standard())
                    );
                    (st, call)
                }
                30 => {
                    let kind = c_int::from(r.byte() % 6) - 1;
                    let mut x = 0.0;
                    let mut b = 0;
                    if r.flag() {
                        (fmi2GetRealStatus::<M>(c, kind, &mut x), Call::GetRealStatus)
                    } else {
                        (
                            fmi2GetBooleanStatus::<M>(c, kind, &mut b),
                            Call::GetBooleanStatus,
                        )
                    }
                }
                31 => {
                    // not provided: one unknown (the output) against one known
                    let (unknown, known) = ([self.api.output], [self.vrs[0]]);
                    let (seed, mut sensitivity) = ([1.0], [0.0]);
                    let st = if fmi3 {
                        fmi3GetDirectionalDerivative::<M>(
                            c,
                            unknown.as_ptr(),
                            1,
                            known.as_ptr(),
                            1,
                            seed.as_ptr(),
                            1,
                            sensitivity.as_mut_ptr(),
                            1,
                        )
                    } else {
                        fmi2GetDirectionalDerivative::<M>(
                            c,
                            unknown.as_ptr(),
                            1,
                            known.as_ptr(),
                            1,
                            seed.as_ptr(),
                            sensitivity.as_mut_ptr(),
                        )
                    };
                    (st, Call::GetDirectionalDerivative)
                }
                32 => (fmi2CancelStep::<M>(c), Call::CancelStep),
                33 => {
                    // a call on a NULL instance
                    let pick = r.byte() % 6;
                    let st = match (fmi3, pick) {
                        (true, 0) => self.step3(null_mut(), 0.0, 1e-3, false),
                        (true, 1) => fmi3SetTime::<M>(null_mut(), 0.0),
                        (true, 2) => {
                            fmi3GetContinuousStateDerivatives::<M>(null_mut(), null_mut(), 0)
                        }
                        (true, 3) => fmi3EnterEventMode::<M>(null_mut()),
                        (true, 4) => {
                            fmi3EnterInitializationMode::<M>(null_mut(), 0, 0.0, 0.0, 0, 0.0)
                        }
                        (true, _) => fmi3GetFloat64::<M>(null_mut(), null(), 0, null_mut(), 0),
                        (false, 0) => fmi2DoStep::<M>(null_mut(), 0.0, 1e-3, 0),
                        (false, 1) => fmi2SetTime::<M>(null_mut(), 0.0),
                        (false, 2) => fmi2GetDerivatives::<M>(null_mut(), null_mut(), 0),
                        (false, 3) => fmi2EnterEventMode::<M>(null_mut()),
                        (false, 4) => fmi2Reset::<M>(null_mut()),
                        (false, _) => fmi2SetFMUstate::<M>(null_mut(), null_mut()),
                    };
                    assert_eq!(
                        status_ok("a call on NULL", st),
                        ERROR,
                        "a call on a NULL instance"
                    );
                    return;
                }
                34 => {
                    // free and instantiate again, either interface, or a refused instantiation
                    let kind = c_int::from(r.byte() % 3) - (r.byte() % 2) as c_int;
                    let bad_guid = r.byte() % 8 == 7;
                    let other = if self.api.fmi3 {
                        // the FMI 2.0 GUID is a wrong token; no logger now and then
                        let kind = if kind == ME { ME } else { CS };
                        let token = if bad_guid {
                            &self.api.guid
                        } else {
                            &self.api.token
                        };
                        let other = self.api.instantiate3(
                            c"other",
                            interface(kind),
                            token,
                            self.logging,
                            !r.null(),
                        );
                        assert_eq!(
                            other.is_null(),
                            bad_guid,
                            "fmi3Instantiate(bad token {bad_guid})"
                        );
                        (other, kind)
                    } else {
                        let guid: &std::ffi::CStr = if bad_guid {
                            c"{00000000-0000-0000-0000-000000000000}"
                        } else {
                            &self.api.guid
                        };
                        let other = self.api.instantiate(c"other", kind, guid, self.logging);
                        assert_eq!(
                            other.is_null(),
                            bad_guid || !(kind == ME || kind == CS),
                            "fmi2Instantiate(kind {kind}, bad GUID {bad_guid})"
                        );
                        (other, kind)
                    };
                    let (other, kind) = other;
                    if !other.is_null() {
                        self.free_all();
                        self.c = other;
                        self.kind = kind;
                        (self.t, self.start, self.accepted) = (0.0, Some(0.0), Some(0.0));
                    }
                    return;
                }
                _ => {
                    // fmi2Get/SetString: refused by these models (no String variables)
                    let vr = [self.vr(r)];
                    let mut v: [*const c_char; 1] = [c"x".as_ptr()];
                    let call = if r.flag() {
                        Call::GetString
                    } else {
                        Call::SetString
                    };
                    // FMI 3.0: nValues 1, or 0 now and then
                    let n_values = self.n_values(r, 1).min(1);
                    let p = v.as_mut_ptr();
                    self.strings(call == Call::GetString, vr.as_ptr(), 1, (p, p), n_values)
                }
            }
        };
        let before = before_bytes(&self.api, c, before, status);
        self.check(call, status, before, expect);
    }

    get_or_set! {
        fn reals(f64, f64) => fmi3GetFloat64, fmi3SetFloat64 | fmi2GetReal, fmi2SetReal; [Call::GetFloat64, Call::SetFloat64];
        fn int32s(c_int, i32) => fmi3GetInt32, fmi3SetInt32 | fmi2GetInteger, fmi2SetInteger; [Call::GetInt32, Call::SetInt32];
        fn booleans(c_int, Boolean3) => fmi3GetBoolean, fmi3SetBoolean | fmi2GetBoolean, fmi2SetBoolean; [Call::GetBoolean, Call::SetBoolean];
        fn strings(*const c_char, *const c_char) => fmi3GetString, fmi3SetString | fmi2GetString, fmi2SetString; [Call::GetString, Call::SetString];
    }

    /// FMI 3.0: `nValues` for `n` value references, now and then another.
    fn n_values(&self, r: &mut Reader, n: usize) -> usize {
        if self.api.fmi3 && r.byte() % 8 == 7 {
            [n + 1, n.wrapping_sub(1), 0, usize::MAX][r.byte() as usize % 4]
        } else {
            n
        }
    }

    /// A `nValues` other than `nValueReferences` is refused.
    fn expect_count(&self, status: c_int, n: usize, n_values: usize) {
        if n != n_values {
            assert_eq!(
                status, ERROR,
                "nValues = {n_values}, nValueReferences = {n}: accepted"
            );
        }
    }

    /// `fmi3DoStep` (its outputs NULL if `null_outputs`); an accepted step returns no event, no
    /// termination, no early return and lastSuccessfulTime = t + h.
    ///
    /// # Safety
    /// `c` NULL or an instance of this model.
    unsafe fn step3(&self, c: Component, t: f64, h: f64, null_outputs: bool) -> c_int {
        let mut flags: [Boolean3; 3] = [7; 3];
        let mut last = f64::NAN;
        let [a, b, e] = flags.each_mut().map(|f| f as *mut Boolean3);
        let st = if null_outputs {
            // SAFETY: NULL outputs, which the adapter refuses before writing.
            unsafe { fmi3DoStep::<M>(c, t, h, 0, a, null_mut(), e, &mut last) }
        } else {
            // SAFETY: writable outputs.
            unsafe { fmi3DoStep::<M>(c, t, h, 0, a, b, e, &mut last) }
        };
        if st == OK || st == WARNING {
            assert!(!null_outputs, "fmi3DoStep accepted a NULL output");
            assert_eq!(
                flags, [0; 3],
                "fmi3DoStep: an event, termination or early return"
            );
            assert_eq!(last, t + h, "fmi3DoStep: lastSuccessfulTime");
        }
        st
    }

    fn state(&mut self, r: &mut Reader) -> FmuState {
        let i = r.byte() as usize;
        if self.states.is_empty() || i % 8 == 7 {
            return self.garbage(r);
        }
        self.states[i % self.states.len()]
    }

    /// NULL, or a pointer to memory that is not an FMU state (never freed memory).
    fn garbage(&mut self, r: &mut Reader) -> FmuState {
        static JUNK: [u64; 8] = [0x0101_0101_0101_0101; 8];
        if r.flag() {
            null_mut()
        } else {
            JUNK.as_ptr() as FmuState
        }
    }

    fn check(&mut self, call: Call, status: c_int, before: Option<Vec<u8>>, expect: Expect) {
        status_ok(call.name_in(self.api.standard()), status);
        if let Some(only) = call.interface_in(self.api.standard()) {
            let mine = if self.kind == ME {
                sfjrm::fmi::state_machine::Interface::ModelExchange
            } else {
                sfjrm::fmi::state_machine::Interface::CoSimulation
            };
            if only != mine {
                assert_eq!(
                    status,
                    ERROR,
                    "{} on an instance of the other interface",
                    call.name_in(self.api.standard())
                );
            }
        }
        let accepted = status == OK || status == WARNING;
        if let Some(t) = expect.set_time
            && accepted
        {
            assert!(t.is_finite(), "fmi2SetTime accepted {t}");
            if let Some(floor) = self.accepted {
                assert!(
                    t >= floor - TIME_TOLERANCE * floor.abs().max(1.0),
                    "fmi2SetTime accepted {t}, before the accepted time {floor}"
                );
            }
            self.t = t;
        }
        if let Some((x, n)) = &expect.set_states
            && accepted
        {
            assert_eq!(
                *n,
                self.api.nx(),
                "fmi2SetContinuousStates accepted nx = {n}"
            );
            if let Some(x) = x {
                assert!(
                    x.iter().all(|v| v.is_finite()),
                    "fmi2SetContinuousStates accepted {x:?}"
                );
            }
        }
        if accepted
            && matches!(
                call,
                Call::EnterEventMode
                    | Call::EnterContinuousTimeMode
                    | Call::CompletedIntegratorStep
            )
            && self.accepted.is_some()
        {
            self.accepted = Some(self.t);
        }
        if status != ERROR {
            return;
        }
        let (Some(before), after) = (before, self.api.fingerprint(self.c)) else {
            return;
        };
        if after.as_deref() == Some(&before[..]) {
            return;
        }
        assert!(
            expect.may_fail_into_error,
            "{} returned fmi2Error and changed the instance",
            call.name_in(self.api.standard())
        );
        // The failed step entered the error state: the getters work, a step is refused.
        let mut x = 0.0;
        let got = self.api.get_real(self.c, self.api.output, &mut x);
        assert!(
            got == OK || got == WARNING,
            "fmi2GetReal in the error state returned {got}"
        );
        let probe = self.api.fingerprint(self.c);
        // SAFETY: an instance of this model.
        let got = unsafe {
            if self.api.fmi3 {
                self.step3(self.c, self.t, 1e-3, false)
            } else {
                fmi2DoStep::<M>(self.c, self.t, 1e-3, 0)
            }
        };
        assert_eq!(
            got, ERROR,
            "fmi2DoStep failed and changed the instance, but a valid step returned {got}"
        );
        assert_eq!(
            self.api.fingerprint(self.c),
            probe,
            "fmi2DoStep in the error state changed the instance"
        );
    }
}
