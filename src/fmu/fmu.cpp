#include "rigdrive/fmu/fmu.hpp"

#include <dlfcn.h>
#include <zip.h>

#include <cctype>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>

namespace rigdrive::fmu {

namespace fs = std::filesystem;

namespace {

const char* status_name(fmi2Status s) {
  switch (s) {
    case fmi2OK: return "fmi2OK";
    case fmi2Warning: return "fmi2Warning";
    case fmi2Discard: return "fmi2Discard";
    case fmi2Error: return "fmi2Error";
    case fmi2Fatal: return "fmi2Fatal";
    case fmi2Pending: return "fmi2Pending";
  }
  return "an unknown status";
}

using Zip = std::unique_ptr<zip_t, decltype(&zip_discard)>;

Zip open_zip(const fs::path& file) {
  if (!fs::is_regular_file(file)) throw FmuError(file.string() + ": no such FMU file");
  int code = 0;
  zip_t* z = zip_open(file.c_str(), ZIP_RDONLY, &code);
  if (z == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    const std::string what = zip_error_strerror(&error);
    zip_error_fini(&error);
    throw FmuError(file.string() + ": not an FMU (an FMU is a zip archive): " + what);
  }
  return Zip(z, &zip_discard);
}

std::string read_entry(zip_t* z, zip_int64_t index, const fs::path& file, const std::string& name) {
  zip_stat_t st;
  if (zip_stat_index(z, static_cast<zip_uint64_t>(index), 0, &st) != 0) throw FmuError(file.string() + ": cannot read " + name);
  std::unique_ptr<zip_file_t, decltype(&zip_fclose)> f(zip_fopen_index(z, static_cast<zip_uint64_t>(index), 0), &zip_fclose);
  if (!f) throw FmuError(file.string() + ": cannot open " + name + " in the archive: " + zip_strerror(z));
  std::string bytes(static_cast<std::size_t>(st.size), '\0');
  zip_int64_t got = 0;
  while (got < static_cast<zip_int64_t>(st.size)) {
    const zip_int64_t n = zip_fread(f.get(), bytes.data() + got, st.size - static_cast<zip_uint64_t>(got));
    if (n <= 0) throw FmuError(file.string() + ": " + name + " is truncated or corrupt in the archive");
    got += n;
  }
  return bytes;
}

std::string description_text(zip_t* z, const fs::path& file) {
  const zip_int64_t index = zip_name_locate(z, "modelDescription.xml", 0);
  if (index < 0) throw FmuError(file.string() + ": no modelDescription.xml at the top of the archive (not an FMU)");
  return read_entry(z, index, file, "modelDescription.xml");
}

// Every entry into `dir`; names that would leave it (absolute, "..") are refused.
void unpack(zip_t* z, const fs::path& file, const fs::path& dir) {
  const zip_int64_t n = zip_get_num_entries(z, 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* raw = zip_get_name(z, static_cast<zip_uint64_t>(i), 0);
    if (raw == nullptr) throw FmuError(file.string() + ": unreadable entry name in the archive");
    const std::string name = raw;
    const fs::path rel = fs::path(name).lexically_normal();
    if (rel.is_absolute() || rel.empty() || *rel.begin() == "..") {
      throw FmuError(file.string() + ": archive entry \"" + name + "\" points outside the FMU");
    }
    const fs::path target = dir / rel;
    if (!name.empty() && name.back() == '/') {
      fs::create_directories(target);
      continue;
    }
    fs::create_directories(target.parent_path());
    const std::string bytes = read_entry(z, i, file, name);
    std::ofstream out(target, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw FmuError(file.string() + ": cannot unpack " + name + " to " + target.string());
  }
}

fs::path make_private_directory() {
  std::string templ = (fs::temp_directory_path() / "rigdrive-fmu-XXXXXX").string();
  if (mkdtemp(templ.data()) == nullptr) throw FmuError("cannot create a temporary directory to unpack the FMU in " + fs::temp_directory_path().string());
  return templ;
}

// RFC 8089 file URI; characters outside the unreserved set and '/' are percent-encoded.
std::string file_uri(const fs::path& dir) {
  std::string uri = "file://";
  for (const unsigned char ch : dir.string()) {
    if (std::isalnum(ch) || ch == '/' || ch == '-' || ch == '_' || ch == '.' || ch == '~') {
      uri += static_cast<char>(ch);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", ch);
      uri += hex;
    }
  }
  return uri;
}

}  // namespace

ModelDescription read_model_description(const fs::path& fmu_file) {
  const Zip z = open_zip(fmu_file);
  return parse_model_description(description_text(z.get(), fmu_file), fmu_file.string() + "!modelDescription.xml");
}

std::vector<std::string> archive_files(const fs::path& fmu_file) {
  const Zip z = open_zip(fmu_file);
  std::vector<std::string> names;
  const zip_int64_t n = zip_get_num_entries(z.get(), 0);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(z.get(), static_cast<zip_uint64_t>(i), 0);
    if (name != nullptr && *name != '\0' && name[std::strlen(name) - 1] != '/') names.emplace_back(name);
  }
  return names;
}

Fmu::Fmu(const fs::path& fmu_file) : file_(fmu_file) {
  const Zip z = open_zip(file_);
  description_ = parse_model_description(description_text(z.get(), file_), file_.string() + "!modelDescription.xml");
  if (!description_.co_simulation) {
    throw FmuError(file_.string() + ": the FMU has no co-simulation interface (" +
                   (description_.model_exchange ? "Model Exchange only" : "no <CoSimulation> element") +
                   "): export it for FMI 2.0 Co-Simulation, with its solver inside");
  }
  const std::string id = description_.co_simulation->model_identifier;
  const std::string binary = "binaries/linux64/" + id + ".so";
  if (zip_name_locate(z.get(), binary.c_str(), 0) < 0) {
    std::string platforms;
    const zip_int64_t n = zip_get_num_entries(z.get(), 0);
    for (zip_int64_t i = 0; i < n; ++i) {
      const std::string name = zip_get_name(z.get(), static_cast<zip_uint64_t>(i), 0);
      if (name.rfind("binaries/", 0) != 0) continue;
      const std::string platform = name.substr(9, name.find('/', 9) - 9);
      if (!platform.empty() && platforms.find(platform) == std::string::npos) platforms += (platforms.empty() ? "" : ", ") + platform;
    }
    throw FmuError(file_.string() + ": no linux64 binary " + binary + " in the FMU (" +
                   (platforms.empty() ? "it carries no binaries at all" : "it carries binaries for " + platforms) +
                   "): export it for Linux 64-bit, or with its C sources and build them");
  }
  unpacked_ = make_private_directory();
  try {
    unpack(z.get(), file_, unpacked_);
    fs::create_directories(unpacked_ / "resources");
    resource_uri_ = file_uri(unpacked_ / "resources");
    const fs::path so = unpacked_ / binary;
    library_ = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (library_ == nullptr) throw FmuError(file_.string() + ": cannot load " + binary + ": " + dlerror());
    const auto resolve = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(library_, name));
      if (fn == nullptr) throw FmuError(file_.string() + ": " + binary + " does not export " + name + ", which FMI 2.0 co-simulation requires");
    };
    resolve(functions_.get_version, "fmi2GetVersion");
    resolve(functions_.instantiate, "fmi2Instantiate");
    resolve(functions_.free_instance, "fmi2FreeInstance");
    resolve(functions_.setup_experiment, "fmi2SetupExperiment");
    resolve(functions_.enter_initialization_mode, "fmi2EnterInitializationMode");
    resolve(functions_.exit_initialization_mode, "fmi2ExitInitializationMode");
    resolve(functions_.terminate, "fmi2Terminate");
    resolve(functions_.reset, "fmi2Reset");
    resolve(functions_.get_real, "fmi2GetReal");
    resolve(functions_.set_real, "fmi2SetReal");
    resolve(functions_.do_step, "fmi2DoStep");
  } catch (...) {
    if (library_ != nullptr) dlclose(library_);
    std::error_code ec;
    fs::remove_all(unpacked_, ec);
    throw;
  }
}

Fmu::~Fmu() {
  if (library_ != nullptr) dlclose(library_);
  std::error_code ec;
  fs::remove_all(unpacked_, ec);
}

const ScalarVariable& Fmu::real_variable(const std::string& name, std::span<const Causality> allowed,
                                         const std::string& role) const {
  const ScalarVariable* v = description_.find(name);
  if (v == nullptr) {
    std::string have;
    for (const Causality c : allowed) {
      for (const std::string& n : real_names(c)) have += (have.empty() ? "" : ", ") + n;
    }
    throw FmuError(file_.string() + ": no variable \"" + name + "\" (wanted as " + role + "); its Real " + role + "s are: " +
                   (have.empty() ? "none" : have));
  }
  if (v->type != VariableType::real) {
    throw FmuError(file_.string() + ": variable \"" + name + "\" (wanted as " + role + ") is " + to_string(v->type) +
                   ", rigdrive exchanges Real variables only");
  }
  for (const Causality c : allowed) {
    if (v->causality == c) return *v;
  }
  throw FmuError(file_.string() + ": variable \"" + name + "\" (wanted as " + role + ") has causality " +
                 to_string(v->causality));
}

std::vector<std::string> Fmu::real_names(Causality causality) const {
  std::vector<std::string> names;
  for (const ScalarVariable& v : description_.variables) {
    if (v.type == VariableType::real && v.causality == causality) names.push_back(v.name);
  }
  return names;
}

Instance::Instance(const Fmu& fmu, const std::string& instance_name) : fmu_(fmu) {
  callbacks_.logger = &Instance::logger;
  callbacks_.allocateMemory = &std::calloc;
  callbacks_.freeMemory = &std::free;
  callbacks_.stepFinished = nullptr;
  callbacks_.componentEnvironment = this;
  component_ = fmu_.functions().instantiate(instance_name.c_str(), fmi2CoSimulation, fmu_.description().guid.c_str(),
                                            fmu_.resource_uri().c_str(), &callbacks_, fmi2False, fmi2True);
  if (component_ == nullptr) {
    std::string text = fmu_.file().string() + ": fmi2Instantiate failed";
    for (const std::string& line : log_) text += "\n  " + line;
    throw FmuError(text);
  }
}

Instance::~Instance() {
  if (initialized_ && !failed_) fmu_.functions().terminate(component_);
  fmu_.functions().free_instance(component_);
}

void Instance::logger(fmi2ComponentEnvironment env, fmi2String, fmi2Status status, fmi2String category,
                      fmi2String message, ...) {
  if (env == nullptr || message == nullptr) return;
  auto& self = *static_cast<Instance*>(env);
  char text[1024];
  va_list args;
  va_start(args, message);
  std::vsnprintf(text, sizeof text, message, args);
  va_end(args);
  self.log_.push_back(std::string("[") + status_name(status) + (category && *category ? std::string(" ") + category : "") + "] " + text);
}

void Instance::fail(const std::string& call, fmi2Status status) const {
  failed_ = true;
  std::string text = fmu_.file().string() + ": " + call + " returned " + status_name(status);
  if (log_.empty()) {
    text += " (the FMU logged nothing)";
  } else {
    text += "; the FMU logged:";
    for (const std::string& line : log_) text += "\n  " + line;
  }
  throw FmuError(text);
}

void Instance::check(const char* call, fmi2Status status) const {
  if (status != fmi2OK && status != fmi2Warning) fail(call, status);
}

void Instance::setup_experiment(double start_time, double stop_time) {
  const fmi2Boolean has_stop = stop_time > start_time ? fmi2True : fmi2False;
  check("fmi2SetupExperiment", fmu_.functions().setup_experiment(component_, fmi2False, 0.0, start_time, has_stop, stop_time));
}

void Instance::enter_initialization_mode() {
  check("fmi2EnterInitializationMode", fmu_.functions().enter_initialization_mode(component_));
}

void Instance::exit_initialization_mode() {
  check("fmi2ExitInitializationMode", fmu_.functions().exit_initialization_mode(component_));
  initialized_ = true;
}

void Instance::set_real(std::span<const fmi2ValueReference> refs, std::span<const double> values) {
  check("fmi2SetReal", fmu_.functions().set_real(component_, refs.data(), refs.size(), values.data()));
}

void Instance::get_real(std::span<const fmi2ValueReference> refs, std::span<double> values) {
  check("fmi2GetReal", fmu_.functions().get_real(component_, refs.data(), refs.size(), values.data()));
}

void Instance::do_step(double communication_point, double step) {
  const fmi2Status s = fmu_.functions().do_step(component_, communication_point, step, fmi2True);
  if (s == fmi2Pending) {
    fail("fmi2DoStep at t = " + std::to_string(communication_point) + " s (asynchronous steps are not supported)", s);
  }
  if (s != fmi2OK && s != fmi2Warning) fail("fmi2DoStep at t = " + std::to_string(communication_point) + " s", s);
}

void Instance::terminate() {
  if (!initialized_) return;
  initialized_ = false;
  check("fmi2Terminate", fmu_.functions().terminate(component_));
}

void Instance::reset() {
  const fmi2Status s = fmu_.functions().reset(component_);
  initialized_ = false;
  if (s != fmi2OK && s != fmi2Warning) fail("fmi2Reset (the FMU cannot reset, so it cannot play a second drive from rest)", s);
}

}  // namespace rigdrive::fmu
