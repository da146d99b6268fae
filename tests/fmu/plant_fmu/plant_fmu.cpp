// A test FMU: a plant of rigdrive-sim (the trailer or the corners vehicle, chosen at compile time
// by RIGDRIVE_FMU_CORNERS) behind the FMI 2.0 co-simulation entry points, so that the importer
// is tested against a real shared library that it unzips, loads and steps. The model description
// beside it (trailer.xml, corners.xml) gives the same value references:
//   inputs      0 .. n-1     the actuator setpoints [m]
//   outputs   100 .. 100+m-1 the plant's responses
//   parameters 200 sample_rate_hz, 201 substeps, 202 body_mass
// A communication step must equal 1 / sample_rate_hz (the plant integrates one sample per step).
// RIGDRIVE_FMU_FAIL_AT_STEP makes the step of that index fail, RIGDRIVE_FMU_NO_RESET makes
// fmi2Reset fail, both after logging why: the bad FMUs of the importer's tests.
//
// Only the entry points an importer of co-simulation calls are exported.

#include "rigdrive/fmu/fmi2.hpp"
#include "rigdrive/sim/corners.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#define FMU_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

constexpr const char* guid = "{7b3f2a9e-rigdrive-test-plant}";
constexpr fmi2ValueReference output_base = 100, parameter_base = 200;

struct Slave {
  fmi2CallbackFunctions callbacks{};
  std::string name;
  double sample_rate_hz = 204.8;
  double substeps = 10;
  double body_mass = 0;
  std::unique_ptr<rigdrive::sim::Plant> plant;  // made at fmi2ExitInitializationMode
  std::vector<double> inputs, positions, outputs, reported;
  long long steps = 0;

  void log(fmi2Status status, const std::string& message) const {
    if (callbacks.logger != nullptr) callbacks.logger(callbacks.componentEnvironment, name.c_str(), status, "logStatusError", "%s", message.c_str());
  }
};

#ifdef RIGDRIVE_FMU_CORNERS
constexpr int actuators = 4, responses = 8;
double default_body_mass() { return rigdrive::sim::CornersParams{}.body_mass; }
std::unique_ptr<rigdrive::sim::Plant> make_plant(const Slave& s) {
  rigdrive::sim::CornersParams p;
  p.sample_rate_hz = s.sample_rate_hz;
  p.substeps = static_cast<int>(s.substeps);
  p.body_mass = s.body_mass;
  return std::make_unique<rigdrive::sim::CornersVehicle>(p);
}
#else
constexpr int actuators = 2, responses = 2;
double default_body_mass() { return rigdrive::sim::TrailerParams{}.body_mass; }
std::unique_ptr<rigdrive::sim::Plant> make_plant(const Slave& s) {
  rigdrive::sim::TrailerParams p;
  p.sample_rate_hz = s.sample_rate_hz;
  p.substeps = static_cast<int>(s.substeps);
  p.body_mass = s.body_mass;
  return std::make_unique<rigdrive::sim::TrailerAxle>(p);
}
#endif

void start_values(Slave& s) {
  s.sample_rate_hz = 204.8;
  s.substeps = 10;
  s.body_mass = default_body_mass();
  s.plant.reset();
  s.inputs.assign(actuators, 0.0);
  s.positions.assign(actuators, 0.0);
  s.outputs.assign(responses, 0.0);
  s.reported.assign(responses, 0.0);
  s.steps = 0;
}

double* parameter(Slave& s, fmi2ValueReference vr) {
  switch (vr) {
    case parameter_base: return &s.sample_rate_hz;
    case parameter_base + 1: return &s.substeps;
    case parameter_base + 2: return &s.body_mass;
    default: return nullptr;
  }
}

}  // namespace

FMU_EXPORT const char* fmi2GetTypesPlatform() { return "default"; }
FMU_EXPORT const char* fmi2GetVersion() { return "2.0"; }

FMU_EXPORT fmi2Component fmi2Instantiate(fmi2String instance_name, fmi2Type type, fmi2String fmu_guid, fmi2String,
                                         const fmi2CallbackFunctions* callbacks, fmi2Boolean, fmi2Boolean) {
  auto s = std::make_unique<Slave>();
  if (callbacks != nullptr) s->callbacks = *callbacks;
  s->name = instance_name != nullptr ? instance_name : "";
  if (type != fmi2CoSimulation) {
    s->log(fmi2Error, "only co-simulation is implemented");
    return nullptr;
  }
  if (fmu_guid == nullptr || std::string(fmu_guid) != guid) {
    s->log(fmi2Error, std::string("GUID mismatch: ") + (fmu_guid ? fmu_guid : "(null)"));
    return nullptr;
  }
  start_values(*s);
  return s.release();
}

FMU_EXPORT void fmi2FreeInstance(fmi2Component c) { delete static_cast<Slave*>(c); }

FMU_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) {
  return fmi2OK;
}

FMU_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component) { return fmi2OK; }

FMU_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  Slave& s = *static_cast<Slave*>(c);
  try {
    s.plant = make_plant(s);
    s.plant->reset();
    s.plant->sample(s.positions, s.outputs);
    return fmi2OK;
  } catch (const std::exception& e) {
    s.log(fmi2Error, std::string("bad parameters: ") + e.what());
    return fmi2Error;
  }
}

FMU_EXPORT fmi2Status fmi2Terminate(fmi2Component) { return fmi2OK; }

FMU_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  Slave& s = *static_cast<Slave*>(c);
#ifdef RIGDRIVE_FMU_NO_RESET
  s.log(fmi2Error, "fmi2Reset is not supported by this model");
  return fmi2Error;
#else
  start_values(s);
  return fmi2OK;
#endif
}

FMU_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], std::size_t nvr, const fmi2Real value[]) {
  Slave& s = *static_cast<Slave*>(c);
  for (std::size_t i = 0; i < nvr; ++i) {
    if (vr[i] < static_cast<fmi2ValueReference>(actuators)) {
      s.inputs[vr[i]] = value[i];
    } else if (double* p = parameter(s, vr[i])) {
      if (s.plant) {
        s.log(fmi2Error, "parameters are fixed after initialization");
        return fmi2Error;
      }
      *p = value[i];
    } else {
      s.log(fmi2Error, "fmi2SetReal: value reference " + std::to_string(vr[i]) + " is not settable");
      return fmi2Error;
    }
  }
  return fmi2OK;
}

FMU_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], std::size_t nvr, fmi2Real value[]) {
  Slave& s = *static_cast<Slave*>(c);
  for (std::size_t i = 0; i < nvr; ++i) {
    if (vr[i] < static_cast<fmi2ValueReference>(actuators)) {
      value[i] = s.inputs[vr[i]];
    } else if (vr[i] >= output_base && vr[i] < output_base + responses) {
      value[i] = s.outputs[vr[i] - output_base];
    } else if (double* p = parameter(s, vr[i])) {
      value[i] = *p;
    } else {
      s.log(fmi2Error, "fmi2GetReal: no value reference " + std::to_string(vr[i]));
      return fmi2Error;
    }
  }
  return fmi2OK;
}

FMU_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean) {
  Slave& s = *static_cast<Slave*>(c);
  if (!s.plant) {
    s.log(fmi2Error, "fmi2DoStep before initialization");
    return fmi2Error;
  }
  if (std::abs(h * s.sample_rate_hz - 1.0) > 1e-9) {
    s.log(fmi2Error, "communication step " + std::to_string(h) + " s is not 1 / sample_rate_hz = " +
                         std::to_string(1.0 / s.sample_rate_hz) + " s");
    return fmi2Error;
  }
#ifdef RIGDRIVE_FMU_FAIL_AT_STEP
  if (s.steps == RIGDRIVE_FMU_FAIL_AT_STEP) {
    s.log(fmi2Error, "solver failure at t = " + std::to_string(t) + " s: step size too small");
    return fmi2Error;
  }
#else
  (void)t;
#endif
  s.plant->step(s.inputs, s.positions, s.reported);  // reports the state at t, then advances
  s.plant->sample(s.positions, s.outputs);
  ++s.steps;
  return fmi2OK;
}
