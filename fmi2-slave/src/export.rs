//! `export_fmu!(Model)`: the FMI 2.0 common and co-simulation functions as C symbols.
//!
//! Each exported function is assigned to the matching `fmi-sys` function-pointer type
//! (`fmi2DoStepTYPE` ...), so a signature that drifts from the official headers fails to compile.
//! Use it once, in a `cdylib` crate that contains nothing else.

#[macro_export]
macro_rules! export_fmu {
    ($model:ty) => {
        mod fmi2_exports {
            use super::*;
            use $crate::ffi;
            use $crate::fmi2::*;
            type M = $model;

            macro_rules! checked {
                ($name:ident : $ty:ty) => {
                    const _: $ty = Some($name);
                };
            }

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::std::os::raw::c_char {
                ffi::types_platform()
            }
            checked!(fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE);

            #[unsafe(no_mangle)]
            pub extern "C" fn fmi2GetVersion() -> *const ::std::os::raw::c_char {
                ffi::version()
            }
            checked!(fmi2GetVersion: fmi2GetVersionTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status {
                unsafe { ffi::set_debug_logging::<M>(c, on, n, categories) }
            }
            checked!(fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Instantiate(
                name: fmi2String,
                kind: fmi2Type,
                guid: fmi2String,
                resources: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { ffi::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on) }
            }
            checked!(fmi2Instantiate: fmi2InstantiateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { ffi::free_instance::<M>(c) }
            }
            checked!(fmi2FreeInstance: fmi2FreeInstanceTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetupExperiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real, start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status {
                unsafe { ffi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }
            checked!(fmi2SetupExperiment: fmi2SetupExperimentTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::enter_initialization_mode::<M>(c) }
            }
            checked!(fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::exit_initialization_mode::<M>(c) }
            }
            checked!(fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::terminate::<M>(c) }
            }
            checked!(fmi2Terminate: fmi2TerminateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::reset::<M>(c) }
            }
            checked!(fmi2Reset: fmi2ResetTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
                unsafe { ffi::get_real::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2GetReal: fmi2GetRealTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status {
                unsafe { ffi::get_integer::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2GetInteger: fmi2GetIntegerTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Boolean) -> fmi2Status {
                unsafe { ffi::get_boolean::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2GetBoolean: fmi2GetBooleanTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2String) -> fmi2Status {
                unsafe { ffi::get_string::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2GetString: fmi2GetStringTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
                unsafe { ffi::set_real::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2SetReal: fmi2SetRealTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status {
                unsafe { ffi::set_integer::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2SetInteger: fmi2SetIntegerTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Boolean) -> fmi2Status {
                unsafe { ffi::set_boolean::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2SetBoolean: fmi2SetBooleanTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2String) -> fmi2Status {
                unsafe { ffi::set_string::<M>(c, vr, nvr, value) }
            }
            checked!(fmi2SetString: fmi2SetStringTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::get_fmu_state::<M>(c, state) }
            }
            checked!(fmi2GetFMUstate: fmi2GetFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::set_fmu_state::<M>(c, state) }
            }
            checked!(fmi2SetFMUstate: fmi2SetFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::free_fmu_state::<M>(c, state) }
            }
            checked!(fmi2FreeFMUstate: fmi2FreeFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
                unsafe { ffi::serialized_fmu_state_size::<M>(c, state, size) }
            }
            checked!(fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status {
                unsafe { ffi::serialize_fmu_state::<M>(c, state, bytes, size) }
            }
            checked!(fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { ffi::deserialize_fmu_state::<M>(c, bytes, size, state) }
            }
            checked!(fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _unknown: *const fmi2ValueReference,
                _n_unknown: usize,
                _known: *const fmi2ValueReference,
                _n_known: usize,
                _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { ffi::get_directional_derivative::<M>(c) }
            }
            checked!(fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *const fmi2Real) -> fmi2Status {
                unsafe { ffi::set_real_input_derivatives::<M>(c) }
            }
            checked!(fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _nvr: usize, _order: *const fmi2Integer, _value: *mut fmi2Real) -> fmi2Status {
                unsafe { ffi::get_real_output_derivatives::<M>(c) }
            }
            checked!(fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_set_prior: fmi2Boolean) -> fmi2Status {
                unsafe { ffi::do_step::<M>(c, t, h, no_set_prior) }
            }
            checked!(fmi2DoStep: fmi2DoStepTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe { ffi::cancel_step::<M>(c) }
            }
            checked!(fmi2CancelStep: fmi2CancelStepTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
                unsafe { ffi::get_status::<M, fmi2Status>(c, kind, value, |_, _| None) }
            }
            checked!(fmi2GetStatus: fmi2GetStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
                unsafe { ffi::get_status::<M, fmi2Real>(c, kind, value, ffi::real_status::<M>) }
            }
            checked!(fmi2GetRealStatus: fmi2GetRealStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status {
                unsafe { ffi::get_status::<M, fmi2Integer>(c, kind, value, |_, _| None) }
            }
            checked!(fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
                unsafe { ffi::get_status::<M, fmi2Boolean>(c, kind, value, ffi::boolean_status::<M>) }
            }
            checked!(fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE);

            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, kind: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status {
                unsafe { ffi::get_status::<M, fmi2String>(c, kind, value, |_, _| None) }
            }
            checked!(fmi2GetStringStatus: fmi2GetStringStatusTYPE);
        }
    };
}
