#pragma once
// An FMI 2.0 co-simulation FMU, imported on the standard's C API (fmi2.hpp): the .fmu (a zip)
// unpacked with libzip into a private temporary directory, modelDescription.xml read, and
// binaries/linux64/<modelIdentifier>.so loaded with dlopen. Instance is one slave of it, whose
// logger callback keeps every message the FMU sends, so that a failure says what the FMU said.
//
// Every error is an FmuError naming the file and what is wrong: not a zip, no model description,
// no co-simulation interface, no linux64 binary (with the platforms it has), a missing entry
// point, a variable that is missing or of the wrong type or causality, a call that failed.

#include "rigdrive/fmu/fmi2.hpp"
#include "rigdrive/fmu/model_description.hpp"

#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::fmu {

class FmuError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The entry points an importer of co-simulation calls, resolved from the binary.
struct Fmi2Functions {
  fmi2GetVersionTYPE get_version = nullptr;
  fmi2InstantiateTYPE instantiate = nullptr;
  fmi2FreeInstanceTYPE free_instance = nullptr;
  fmi2SetupExperimentTYPE setup_experiment = nullptr;
  fmi2EnterInitializationModeTYPE enter_initialization_mode = nullptr;
  fmi2ExitInitializationModeTYPE exit_initialization_mode = nullptr;
  fmi2TerminateTYPE terminate = nullptr;
  fmi2ResetTYPE reset = nullptr;
  fmi2GetRealTYPE get_real = nullptr;
  fmi2SetRealTYPE set_real = nullptr;
  fmi2DoStepTYPE do_step = nullptr;
};

// Only the description, without loading the binary (what `rigdrive fmu info` shows): the zip's
// modelDescription.xml, parsed.
ModelDescription read_model_description(const std::filesystem::path& fmu_file);
// The names of the files in the FMU (zip entries, directories left out).
std::vector<std::string> archive_files(const std::filesystem::path& fmu_file);

class Fmu {
 public:
  // Unpacks, reads, checks for co-simulation and loads the binary; throws FmuError.
  explicit Fmu(const std::filesystem::path& fmu_file);
  ~Fmu();
  Fmu(const Fmu&) = delete;
  Fmu& operator=(const Fmu&) = delete;

  const std::filesystem::path& file() const { return file_; }
  const ModelDescription& description() const { return description_; }
  const Fmi2Functions& functions() const { return functions_; }
  // "file://..." URI of the unpacked resources/ folder, as fmi2Instantiate wants it.
  const std::string& resource_uri() const { return resource_uri_; }

  // The Real variable `name` whose causality is one of `allowed`; `role` ("drive input",
  // "response output", "parameter") says in the message what it was wanted for.
  const ScalarVariable& real_variable(const std::string& name, std::span<const Causality> allowed,
                                      const std::string& role) const;
  // The Real variables of that causality, in the description's order.
  std::vector<std::string> real_names(Causality causality) const;

 private:
  std::filesystem::path file_;
  std::filesystem::path unpacked_;
  ModelDescription description_;
  std::string resource_uri_;
  void* library_ = nullptr;
  Fmi2Functions functions_;
};

// One co-simulation slave. Calls that do not return fmi2OK or fmi2Warning throw FmuError with
// the call, its status and the messages the FMU logged since the last clear_log().
class Instance {
 public:
  explicit Instance(const Fmu& fmu, const std::string& instance_name = "rigdrive");
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;

  // stop_time <= start_time: no stop time (an open-ended run).
  void setup_experiment(double start_time, double stop_time);
  void enter_initialization_mode();
  void exit_initialization_mode();
  void set_real(std::span<const fmi2ValueReference> refs, std::span<const double> values);
  void get_real(std::span<const fmi2ValueReference> refs, std::span<double> values);
  void do_step(double communication_point, double step);
  void terminate();
  // Back to the state right after instantiation (fmi2Reset).
  void reset();

  // Every message so far, "[status category] message".
  const std::vector<std::string>& log() const { return log_; }
  void clear_log() { log_.clear(); }

 private:
  [[noreturn]] void fail(const std::string& call, fmi2Status status) const;
  void check(const char* call, fmi2Status status) const;
  static void logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);

  const Fmu& fmu_;
  fmi2CallbackFunctions callbacks_{};
  fmi2Component component_ = nullptr;
  bool initialized_ = false;
  mutable bool failed_ = false;  // a call failed: only fmi2FreeInstance is safe now
  std::vector<std::string> log_;
};

}  // namespace rigdrive::fmu
