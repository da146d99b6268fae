#pragma once
// What an importer needs of an FMU's modelDescription.xml (FMI 2.0, section 2.2): the GUID that
// fmi2Instantiate checks, the co-simulation interface and its model identifier (which names the
// binary), the default experiment's step, and the scalar variables with their value references.
// Read with expat; everything else in the file (units, model structure, annotations) is skipped.

#include <optional>
#include <string>
#include <vector>

namespace rigdrive::fmu {

enum class VariableType { real, integer, boolean, string, enumeration };
enum class Causality { parameter, calculated_parameter, input, output, local, independent };
enum class Variability { constant, fixed, tunable, discrete, continuous };

const char* to_string(VariableType t);
const char* to_string(Causality c);
const char* to_string(Variability v);

struct ScalarVariable {
  std::string name;
  unsigned int value_reference = 0;
  VariableType type = VariableType::real;
  Causality causality = Causality::local;
  Variability variability = Variability::continuous;
  std::optional<double> start;  // Real, Integer, Boolean (as 0/1), Enumeration
  std::string unit;             // Real's unit attribute, or its declared type's
  std::string description;
};

struct CoSimulationInterface {
  std::string model_identifier;
  bool can_handle_variable_step = false;
  bool can_reset = true;  // fmi2Reset is mandatory in FMI 2.0; kept for the messages
};

struct ModelDescription {
  std::string fmi_version;
  std::string model_name;
  std::string guid;
  std::string generation_tool;
  std::optional<CoSimulationInterface> co_simulation;  // absent: Model Exchange only
  bool model_exchange = false;
  std::optional<double> default_step;  // DefaultExperiment stepSize [s]
  std::vector<ScalarVariable> variables;

  // The variable of that name, or null.
  const ScalarVariable* find(const std::string& name) const;
};

// Throws std::runtime_error naming `origin` and the line of the first problem (not XML, not an
// fmiModelDescription of version 2.x, a ScalarVariable without name or valueReference, ...).
ModelDescription parse_model_description(const std::string& xml, const std::string& origin);

}  // namespace rigdrive::fmu
