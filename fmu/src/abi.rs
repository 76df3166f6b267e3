//! The FMI 3.0 C API (`fmi3Functions.h`), written by hand over [`Instance`].
//!
//! Every function an FMI 3.0 importer may look up is exported (fmpy resolves them all when it
//! loads the library); those of interfaces this FMU does not provide (model exchange,
//! scheduled execution, event mode, FMU state, derivatives, clocks, the non-Float64 types)
//! return `fmi3Error` with a logged reason. Each entry point checks its pointers, runs its
//! body under `catch_unwind` — a panic never crosses the C ABI: it is logged, the instance is
//! marked broken (every later call returns `fmi3Error`) and the call returns `fmi3Error`.
//!
//! This module and `runtime::lanes` are the only `unsafe` code of the project: reading the
//! importer's arrays and strings and handing back the instance pointer.

use crate::instance::Instance;
use std::ffi::{CStr, CString, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// `fmi3Status`.
pub type Status = i32;
/// `fmi3OK`.
pub const OK: Status = 0;
/// `fmi3Error`.
pub const ERROR: Status = 3;

/// `fmi3LogMessageCallback`.
pub type LogMessage = unsafe extern "C" fn(
    environment: *mut c_void,
    status: Status,
    category: *const c_char,
    message: *const c_char,
);

/// What the importer gave at instantiation, with the instance.
pub struct Handle {
    instance: Instance,
    name: CString,
    environment: *mut c_void,
    log: Option<LogMessage>,
    logging_on: bool,
    broken: bool,
}

fn cstring(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).unwrap_or_default()
}

fn log_to(log: Option<LogMessage>, environment: *mut c_void, status: Status, name: &str, message: &str) {
    if let Some(log) = log {
        let category = cstring(if status >= ERROR {
            "logStatusError"
        } else {
            "logEvents"
        });
        let message = cstring(&format!("{name}: {message}"));
        // SAFETY: the callback is the importer's, called as FMI specifies, with C strings
        // that live until it returns.
        unsafe { log(environment, status, category.as_ptr(), message.as_ptr()) };
    }
}

impl Handle {
    fn log(&self, status: Status, message: &str) {
        if status >= ERROR || self.logging_on {
            log_to(
                self.log,
                self.environment,
                status,
                &self.name.to_string_lossy(),
                message,
            );
        }
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `instance`: the checks, the unwinding guard and the
/// logging of every entry point.
///
/// # Safety
/// `instance` is null or a pointer from [`fmi3InstantiateCoSimulation`] not yet freed.
unsafe fn with(instance: *mut c_void, body: impl FnOnce(&mut Instance) -> Result<(), String>) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: by the caller's contract, a live Handle made by Box::into_raw.
    let handle = unsafe { &mut *(instance as *mut Handle) };
    if handle.broken {
        handle.log(ERROR, "the instance is unusable after an internal error; free it");
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut handle.instance))) {
        Ok(Ok(())) => OK,
        Ok(Err(message)) => {
            handle.log(ERROR, &message);
            ERROR
        }
        Err(payload) => {
            handle.broken = true;
            handle.log(
                ERROR,
                &format!(
                    "internal error (a bug in ridegen; please report it): {}",
                    panic_text(&*payload)
                ),
            );
            ERROR
        }
    }
}

/// A slice from the importer's array of `n` elements (`null` allowed when `n` is 0).
///
/// # Safety
/// `ptr` points to `n` valid elements when `n > 0`.
unsafe fn slice<'a, T>(ptr: *const T, n: usize) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(format!("a null array of {n} elements"))
    } else {
        // SAFETY: by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
    }
}

/// A mutable slice from the importer's array of `n` elements.
///
/// # Safety
/// `ptr` points to `n` valid, writable elements when `n > 0`.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(format!("a null array of {n} elements"))
    } else {
        // SAFETY: by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
    }
}

/// A string argument (`None` for null).
///
/// # Safety
/// `ptr` is null or a NUL-terminated string.
unsafe fn string(ptr: *const c_char) -> Option<String> {
    // SAFETY: by the caller's contract.
    (!ptr.is_null()).then(|| unsafe { CStr::from_ptr(ptr) }.to_string_lossy().into_owned())
}

static VERSION: &CStr = c"3.0";

/// `fmi3GetVersion`: "3.0".
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    VERSION.as_ptr()
}

/// `fmi3InstantiateCoSimulation`: reads and derives the model in `resourcePath`, checks the
/// instantiation token against it. Null (with the reason logged) on any failure.
///
/// # Safety
/// The strings are null or NUL-terminated; `logMessage` is null or a valid callback.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: *const c_void,
) -> *mut c_void {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: by the caller's contract.
        let (name, token, resources) = unsafe {
            (
                string(instance_name).unwrap_or_else(|| "ridegen".into()),
                string(instantiation_token),
                string(resource_path),
            )
        };
        let fail = |message: String| {
            log_to(log_message, instance_environment, ERROR, &name, &message);
            std::ptr::null_mut()
        };
        let Some(token) = token else {
            return fail("no instantiation token".into());
        };
        let Some(resources) = resources else {
            return fail("no resource path: the FMU's resources/ holds the model".into());
        };
        // FMI 3.0 passes a path; tolerate a file URI as FMI 2.0 importers passed.
        let resources = PathBuf::from(resources.strip_prefix("file://").unwrap_or(&resources));
        match Instance::new(&resources, &token) {
            Ok(instance) => {
                let handle = Box::new(Handle {
                    instance,
                    name: cstring(&name),
                    environment: instance_environment,
                    log: log_message,
                    logging_on,
                    broken: false,
                });
                handle.log(OK, "instantiated");
                Box::into_raw(handle) as *mut c_void
            }
            Err(message) => fail(message),
        }
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// `instance` is null or from [`fmi3InstantiateCoSimulation`], not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: by the caller's contract, made by Box::into_raw and freed once.
        let handle = unsafe { Box::from_raw(instance as *mut Handle) };
        let _ = catch_unwind(AssertUnwindSafe(|| drop(handle)));
    }
}

/// `fmi3SetDebugLogging`: switches the informational messages (errors are always logged).
///
/// # Safety
/// As [`fmi3FreeInstance`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: *mut c_void,
    logging_on: bool,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    if instance.is_null() {
        return ERROR;
    }
    // SAFETY: by the caller's contract.
    unsafe { (*(instance as *mut Handle)).logging_on = logging_on };
    OK
}

/// `fmi3EnterInitializationMode`: the start time; tolerance and stop time are not used (the
/// step is the communication step).
///
/// # Safety
/// As [`fmi3FreeInstance`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    _tolerance_defined: bool,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: bool,
    _stop_time: f64,
) -> Status {
    // SAFETY: by the caller's contract.
    unsafe { with(instance, |i| i.enter_initialization(start_time)) }
}

/// `fmi3ExitInitializationMode`: evaluates the model at the parameters set; step mode.
///
/// # Safety
/// As [`fmi3FreeInstance`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> Status {
    // SAFETY: by the caller's contract.
    unsafe { with(instance, Instance::exit_initialization) }
}

/// `fmi3Terminate`.
///
/// # Safety
/// As [`fmi3FreeInstance`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: *mut c_void) -> Status {
    // SAFETY: by the caller's contract.
    unsafe { with(instance, Instance::terminate) }
}

/// `fmi3Reset`: back to the instantiated state with the start values.
///
/// # Safety
/// As [`fmi3FreeInstance`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: *mut c_void) -> Status {
    // SAFETY: by the caller's contract.
    unsafe {
        with(instance, |i| {
            i.reset();
            Ok(())
        })
    }
}

/// `fmi3GetFloat64`: time, parameters, inputs, outputs (every variable is a scalar, so
/// `nValues == nValueReferences`).
///
/// # Safety
/// As [`fmi3FreeInstance`]; the arrays have the lengths given.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *mut f64,
    n_values: usize,
) -> Status {
    // SAFETY: by the caller's contract.
    unsafe {
        with(instance, |i| {
            let vrs = slice(value_references, n_value_references)?;
            let out = slice_mut(values, n_values)?;
            i.get(vrs, out)
        })
    }
}

/// `fmi3SetFloat64`: parameters (tunable) and inputs.
///
/// # Safety
/// As [`fmi3GetFloat64`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: *mut c_void,
    value_references: *const u32,
    n_value_references: usize,
    values: *const f64,
    n_values: usize,
) -> Status {
    // SAFETY: by the caller's contract.
    unsafe {
        with(instance, |i| {
            let vrs = slice(value_references, n_value_references)?;
            let vals = slice(values, n_values)?;
            i.set(vrs, vals)
        })
    }
}

/// `fmi3DoStep`: one Newmark step of `communicationStepSize` (never returns early, no events).
///
/// # Safety
/// As [`fmi3FreeInstance`]; the out-pointers are null or writable.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    // SAFETY: by the caller's contract.
    unsafe {
        with(instance, |i| {
            let result = i.do_step(current_communication_point, communication_step_size);
            for flag in [event_handling_needed, terminate_simulation, early_return] {
                if !flag.is_null() {
                    *flag = false;
                }
            }
            if !last_successful_time.is_null() {
                *last_successful_time = i.time();
            }
            result
        })
    }
}

/// Logs that a function is not provided and returns `fmi3Error`.
///
/// # Safety
/// As [`fmi3FreeInstance`].
unsafe fn unsupported(instance: *mut c_void, what: &str) -> Status {
    // SAFETY: by the caller's contract.
    unsafe {
        with(instance, |_| {
            Err(format!(
                "{what} is not provided by this FMU (FMI 3.0 co-simulation of Float64 variables, \
                 without event mode, FMU state or derivatives)"
            ))
        })
    }
}

/// Entry points of the interfaces this FMU does not provide: each logs and returns
/// `fmi3Error`. Their parameters are the standard's, unused.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),* $(,)?);)*) => {$(
        #[doc = concat!("`", stringify!($name), "`: not provided (returns `fmi3Error`).")]
        ///
        /// # Safety
        /// As [`fmi3FreeInstance`].
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: *mut c_void, $($arg: $ty),*) -> Status {
            $(let _ = $arg;)*
            // SAFETY: by the caller's contract.
            unsafe { unsupported(instance, stringify!($name)) }
        }
    )*};
}

/// `(vrs, nvrs, values, nvalues)` getters and setters of a type this FMU has no variable of.
macro_rules! no_variables_of_type {
    ($($name:ident($ty:ty);)*) => {
        unsupported! {$(
            $name(vrs: *const u32, n_vrs: usize, values: $ty, n_values: usize);
        )*}
    };
}

no_variables_of_type! {
    fmi3GetFloat32(*mut f32);
    fmi3GetInt8(*mut i8);
    fmi3GetUInt8(*mut u8);
    fmi3GetInt16(*mut i16);
    fmi3GetUInt16(*mut u16);
    fmi3GetInt32(*mut i32);
    fmi3GetUInt32(*mut u32);
    fmi3GetInt64(*mut i64);
    fmi3GetUInt64(*mut u64);
    fmi3GetBoolean(*mut bool);
    fmi3GetString(*mut *const c_char);
    fmi3SetFloat32(*const f32);
    fmi3SetInt8(*const i8);
    fmi3SetUInt8(*const u8);
    fmi3SetInt16(*const i16);
    fmi3SetUInt16(*const u16);
    fmi3SetInt32(*const i32);
    fmi3SetUInt32(*const u32);
    fmi3SetInt64(*const i64);
    fmi3SetUInt64(*const u64);
    fmi3SetBoolean(*const bool);
    fmi3SetString(*const *const c_char);
}

unsupported! {
    fmi3EnterEventMode();
    fmi3EnterStepMode();
    fmi3GetBinary(vrs: *const u32, n_vrs: usize, sizes: *mut usize, values: *mut *const u8, n_values: usize);
    fmi3SetBinary(vrs: *const u32, n_vrs: usize, sizes: *const usize, values: *const *const u8, n_values: usize);
    fmi3GetClock(vrs: *const u32, n_vrs: usize, values: *mut bool);
    fmi3SetClock(vrs: *const u32, n_vrs: usize, values: *const bool);
    fmi3GetNumberOfVariableDependencies(vr: u32, n: *mut usize);
    fmi3GetVariableDependencies(dependent: u32, element_indices_of_dependent: *mut usize, independents: *mut u32, element_indices_of_independents: *mut usize, kinds: *mut i32, n: usize);
    fmi3GetFMUState(state: *mut *mut c_void);
    fmi3SetFMUState(state: *mut c_void);
    fmi3FreeFMUState(state: *mut *mut c_void);
    fmi3SerializedFMUStateSize(state: *mut c_void, size: *mut usize);
    fmi3SerializeFMUState(state: *mut c_void, bytes: *mut u8, size: usize);
    fmi3DeserializeFMUState(bytes: *const u8, size: usize, state: *mut *mut c_void);
    fmi3GetDirectionalDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize);
    fmi3GetAdjointDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize);
    fmi3EnterConfigurationMode();
    fmi3ExitConfigurationMode();
    fmi3GetIntervalDecimal(vrs: *const u32, n_vrs: usize, intervals: *mut f64, qualifiers: *mut i32);
    fmi3GetIntervalFraction(vrs: *const u32, n_vrs: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut i32);
    fmi3GetShiftDecimal(vrs: *const u32, n_vrs: usize, shifts: *mut f64);
    fmi3GetShiftFraction(vrs: *const u32, n_vrs: usize, counters: *mut u64, resolutions: *mut u64);
    fmi3SetIntervalDecimal(vrs: *const u32, n_vrs: usize, intervals: *const f64);
    fmi3SetIntervalFraction(vrs: *const u32, n_vrs: usize, counters: *const u64, resolutions: *const u64);
    fmi3SetShiftDecimal(vrs: *const u32, n_vrs: usize, shifts: *const f64);
    fmi3SetShiftFraction(vrs: *const u32, n_vrs: usize, counters: *const u64, resolutions: *const u64);
    fmi3EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates(discrete_states_need_update: *mut bool, terminate_simulation: *mut bool, nominals_changed: *mut bool, values_changed: *mut bool, next_event_time_defined: *mut bool, next_event_time: *mut f64);
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(no_set_prior: bool, enter_event_mode: *mut bool, terminate_simulation: *mut bool);
    fmi3SetTime(time: f64);
    fmi3SetContinuousStates(states: *const f64, n: usize);
    fmi3GetContinuousStateDerivatives(derivatives: *mut f64, n: usize);
    fmi3GetEventIndicators(indicators: *mut f64, n: usize);
    fmi3GetContinuousStates(states: *mut f64, n: usize);
    fmi3GetNominalsOfContinuousStates(nominals: *mut f64, n: usize);
    fmi3GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates(n: *mut usize);
    fmi3GetOutputDerivatives(vrs: *const u32, n_vrs: usize, orders: *const i32, values: *mut f64, n_values: usize);
    fmi3ActivateModelPartition(clock_reference: u32, activation_time: f64);
}

/// `fmi3InstantiateModelExchange`: not provided (null).
///
/// # Safety
/// None needed; the arguments are not read.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _instance_environment: *mut c_void,
    _log_message: Option<LogMessage>,
) -> *mut c_void {
    std::ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: not provided (null).
///
/// # Safety
/// None needed; the arguments are not read.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    _instance_environment: *mut c_void,
    _log_message: Option<LogMessage>,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> *mut c_void {
    std::ptr::null_mut()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::{instantiation_token, start_values};
    use crate::instance::{MODEL_FILE, STARTS_FILE};
    use std::sync::Mutex;

    unsafe extern "C" fn logger(
        env: *mut c_void,
        status: Status,
        _category: *const c_char,
        message: *const c_char,
    ) {
        // SAFETY: the test passes a Mutex<Vec<String>> as the environment, and C strings.
        let (log, text) = unsafe { (&*(env as *const Mutex<Vec<String>>), CStr::from_ptr(message)) };
        log.lock()
            .unwrap()
            .push(format!("[{status}] {}", text.to_string_lossy()));
    }

    /// A panic inside an entry point's body is caught: the call returns fmi3Error with the
    /// panic's message logged, and the instance refuses every later call.
    #[test]
    fn a_panic_is_caught_logged_and_disables_the_instance() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../models/quarter_car.yaml");
        let model = ridegen_model_spec::spec::load_file(std::path::Path::new(path)).unwrap();
        let dir = std::env::temp_dir().join(format!("ridegen-fmu-abi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let yaml = std::fs::read(path).unwrap();
        let starts = start_values(&model.default_parameters());
        std::fs::write(dir.join(MODEL_FILE), &yaml).unwrap();
        std::fs::write(dir.join(STARTS_FILE), &starts).unwrap();
        let token = cstring(&instantiation_token(&yaml, starts.as_bytes()));
        let resources = cstring(&format!("{}/", dir.display()));
        let log: Mutex<Vec<String>> = Mutex::default();
        let env = &log as *const Mutex<Vec<String>> as *mut c_void;
        // SAFETY: valid strings, a valid callback and environment.
        let instance = unsafe {
            fmi3InstantiateCoSimulation(
                c"panics".as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                env,
                Some(logger),
                std::ptr::null(),
            )
        };
        assert!(!instance.is_null(), "{:?}", log.lock().unwrap());
        // SAFETY: a live instance.
        let status = unsafe { with(instance, |_| panic!("deliberate test panic")) };
        assert_eq!(status, ERROR);
        let last = log.lock().unwrap().last().cloned().unwrap();
        assert!(
            last.contains("deliberate test panic") && last.starts_with("[3]"),
            "{last}"
        );
        // SAFETY: a live instance.
        assert_eq!(
            unsafe { fmi3EnterInitializationMode(instance, false, 0.0, 0.0, false, 0.0) },
            ERROR
        );
        assert!(log.lock().unwrap().last().unwrap().contains("unusable"));
        // SAFETY: a live instance, freed once.
        unsafe { fmi3FreeInstance(instance) };
        let _ = std::fs::remove_dir_all(&dir);
    }
}
