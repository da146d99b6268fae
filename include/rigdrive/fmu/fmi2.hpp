#pragma once
// The part of the FMI 2.0 C API that a co-simulation importer calls, declared here from the
// published standard (FMI 2.0.x, "Functional Mock-up Interface for Model Exchange and
// Co-Simulation", sections 2.1.2-2.1.5 and 4.2): the platform types, the status and callback
// types, and the function types that dlsym resolves. Only the standard's names and signatures
// matter for binary compatibility, so the standard's headers are not needed to build.

#include <cstddef>

extern "C" {

using fmi2Component = void*;
using fmi2ComponentEnvironment = void*;
using fmi2FMUstate = void*;
using fmi2ValueReference = unsigned int;
using fmi2Real = double;
using fmi2Integer = int;
using fmi2Boolean = int;
using fmi2Char = char;
using fmi2String = const fmi2Char*;
using fmi2Byte = char;

inline constexpr fmi2Boolean fmi2True = 1;
inline constexpr fmi2Boolean fmi2False = 0;

enum fmi2Status { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending };
enum fmi2Type { fmi2ModelExchange, fmi2CoSimulation };

using fmi2CallbackLogger = void (*)(fmi2ComponentEnvironment, fmi2String instance_name, fmi2Status, fmi2String category,
                                    fmi2String message, ...);
using fmi2CallbackAllocateMemory = void* (*)(std::size_t count, std::size_t size);
using fmi2CallbackFreeMemory = void (*)(void*);
using fmi2StepFinished = void (*)(fmi2ComponentEnvironment, fmi2Status);

struct fmi2CallbackFunctions {
  fmi2CallbackLogger logger;
  fmi2CallbackAllocateMemory allocateMemory;
  fmi2CallbackFreeMemory freeMemory;
  fmi2StepFinished stepFinished;
  fmi2ComponentEnvironment componentEnvironment;
};

using fmi2GetVersionTYPE = const char* (*)();
using fmi2SetDebugLoggingTYPE = fmi2Status (*)(fmi2Component, fmi2Boolean logging_on, std::size_t categories,
                                               const fmi2String category[]);
using fmi2InstantiateTYPE = fmi2Component (*)(fmi2String instance_name, fmi2Type, fmi2String guid,
                                              fmi2String resource_location, const fmi2CallbackFunctions*,
                                              fmi2Boolean visible, fmi2Boolean logging_on);
using fmi2FreeInstanceTYPE = void (*)(fmi2Component);
using fmi2SetupExperimentTYPE = fmi2Status (*)(fmi2Component, fmi2Boolean tolerance_defined, fmi2Real tolerance,
                                               fmi2Real start_time, fmi2Boolean stop_time_defined, fmi2Real stop_time);
using fmi2EnterInitializationModeTYPE = fmi2Status (*)(fmi2Component);
using fmi2ExitInitializationModeTYPE = fmi2Status (*)(fmi2Component);
using fmi2TerminateTYPE = fmi2Status (*)(fmi2Component);
using fmi2ResetTYPE = fmi2Status (*)(fmi2Component);
using fmi2GetRealTYPE = fmi2Status (*)(fmi2Component, const fmi2ValueReference vr[], std::size_t nvr, fmi2Real value[]);
using fmi2SetRealTYPE = fmi2Status (*)(fmi2Component, const fmi2ValueReference vr[], std::size_t nvr,
                                       const fmi2Real value[]);
using fmi2DoStepTYPE = fmi2Status (*)(fmi2Component, fmi2Real current_communication_point,
                                      fmi2Real communication_step_size, fmi2Boolean no_set_fmu_state_prior);

}  // extern "C"
