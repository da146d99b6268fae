#include "rigdrive/fmu/model_description.hpp"

#include <expat.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>

namespace rigdrive::fmu {

const char* to_string(VariableType t) {
  switch (t) {
    case VariableType::real: return "Real";
    case VariableType::integer: return "Integer";
    case VariableType::boolean: return "Boolean";
    case VariableType::string: return "String";
    case VariableType::enumeration: return "Enumeration";
  }
  return "?";
}

const char* to_string(Causality c) {
  switch (c) {
    case Causality::parameter: return "parameter";
    case Causality::calculated_parameter: return "calculatedParameter";
    case Causality::input: return "input";
    case Causality::output: return "output";
    case Causality::local: return "local";
    case Causality::independent: return "independent";
  }
  return "?";
}

const char* to_string(Variability v) {
  switch (v) {
    case Variability::constant: return "constant";
    case Variability::fixed: return "fixed";
    case Variability::tunable: return "tunable";
    case Variability::discrete: return "discrete";
    case Variability::continuous: return "continuous";
  }
  return "?";
}

const ScalarVariable* ModelDescription::find(const std::string& name) const {
  for (const ScalarVariable& v : variables) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

namespace {

// The parse state: element handlers fill `md`; the first problem is kept and stops the parser.
struct Reader {
  XML_Parser parser = nullptr;
  std::string origin;
  ModelDescription md;
  std::map<std::string, std::string> type_units;  // TypeDefinitions: SimpleType name -> Real unit
  std::string simple_type;                        // inside this SimpleType
  int depth = 0;
  bool root_seen = false;
  bool in_variables = false;
  ScalarVariable* variable = nullptr;  // inside this ScalarVariable
  bool variable_typed = false;
  std::string error;

  std::string where() const {
    return origin + ":" + std::to_string(XML_GetCurrentLineNumber(parser));
  }
  void fail(const std::string& what) {
    if (error.empty()) error = where() + ": " + what;
    XML_StopParser(parser, XML_FALSE);
  }
};

const char* attribute(const char** attrs, const char* name) {
  for (int i = 0; attrs[i] != nullptr; i += 2) {
    if (std::strcmp(attrs[i], name) == 0) return attrs[i + 1];
  }
  return nullptr;
}

bool parse_double(const char* text, double& out) {
  if (text == nullptr || *text == '\0') return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(text, &end);
  return errno == 0 && end != nullptr && *end == '\0';
}

void start_variable(Reader& r, const char** attrs) {
  ScalarVariable v;
  const char* name = attribute(attrs, "name");
  const char* vr = attribute(attrs, "valueReference");
  if (name == nullptr || *name == '\0') return r.fail("a ScalarVariable without a name");
  v.name = name;
  char* end = nullptr;
  const unsigned long ref = vr != nullptr ? std::strtoul(vr, &end, 10) : 0;
  if (vr == nullptr || *vr == '\0' || *end != '\0' || ref > 0xffffffffUL) {
    return r.fail("ScalarVariable \"" + v.name + "\" has no valueReference (or not an unsigned integer)");
  }
  v.value_reference = static_cast<unsigned int>(ref);
  const std::string causality = attribute(attrs, "causality") ? attribute(attrs, "causality") : "local";
  static const std::map<std::string, Causality> causalities = {
      {"parameter", Causality::parameter}, {"calculatedParameter", Causality::calculated_parameter},
      {"input", Causality::input},         {"output", Causality::output},
      {"local", Causality::local},         {"independent", Causality::independent}};
  const auto c = causalities.find(causality);
  if (c == causalities.end()) return r.fail("ScalarVariable \"" + v.name + "\": unknown causality \"" + causality + "\"");
  v.causality = c->second;
  const std::string variability = attribute(attrs, "variability") ? attribute(attrs, "variability") : "continuous";
  static const std::map<std::string, Variability> variabilities = {
      {"constant", Variability::constant}, {"fixed", Variability::fixed}, {"tunable", Variability::tunable},
      {"discrete", Variability::discrete}, {"continuous", Variability::continuous}};
  const auto va = variabilities.find(variability);
  if (va == variabilities.end()) return r.fail("ScalarVariable \"" + v.name + "\": unknown variability \"" + variability + "\"");
  v.variability = va->second;
  if (const char* d = attribute(attrs, "description")) v.description = d;
  r.md.variables.push_back(std::move(v));
  r.variable = &r.md.variables.back();
  r.variable_typed = false;
}

void start_type(Reader& r, const std::string& element, const char** attrs) {
  static const std::map<std::string, VariableType> types = {{"Real", VariableType::real},
                                                            {"Integer", VariableType::integer},
                                                            {"Boolean", VariableType::boolean},
                                                            {"String", VariableType::string},
                                                            {"Enumeration", VariableType::enumeration}};
  const auto t = types.find(element);
  if (t == types.end()) return;  // Annotations and the like
  ScalarVariable& v = *r.variable;
  if (r.variable_typed) return r.fail("ScalarVariable \"" + v.name + "\" declares two types");
  r.variable_typed = true;
  v.type = t->second;
  if (const char* start = attribute(attrs, "start")) {
    double value = 0;
    if (v.type == VariableType::boolean) {
      if (std::strcmp(start, "true") == 0 || std::strcmp(start, "1") == 0) value = 1;
      else if (std::strcmp(start, "false") == 0 || std::strcmp(start, "0") == 0) value = 0;
      else return r.fail("ScalarVariable \"" + v.name + "\": Boolean start \"" + start + "\" is not true or false");
      v.start = value;
    } else if (v.type != VariableType::string) {
      if (!parse_double(start, value)) return r.fail("ScalarVariable \"" + v.name + "\": start \"" + start + "\" is not a number");
      v.start = value;
    }
  }
  if (v.type == VariableType::real) {
    if (const char* unit = attribute(attrs, "unit")) {
      v.unit = unit;
    } else if (const char* declared = attribute(attrs, "declaredType")) {
      const auto u = r.type_units.find(declared);
      if (u != r.type_units.end()) v.unit = u->second;
    }
  }
}

void XMLCALL on_start(void* data, const char* element, const char** attrs) {
  Reader& r = *static_cast<Reader*>(data);
  ++r.depth;
  const std::string e = element;
  if (r.depth == 1) {
    if (e != "fmiModelDescription") return r.fail("the root element is <" + e + ">, not <fmiModelDescription>");
    r.root_seen = true;
    const char* version = attribute(attrs, "fmiVersion");
    r.md.fmi_version = version ? version : "";
    if (r.md.fmi_version.rfind("2.", 0) != 0) {
      return r.fail("fmiVersion is \"" + r.md.fmi_version + "\": rigdrive imports FMI 2.0 FMUs");
    }
    r.md.model_name = attribute(attrs, "modelName") ? attribute(attrs, "modelName") : "";
    r.md.guid = attribute(attrs, "guid") ? attribute(attrs, "guid") : "";
    r.md.generation_tool = attribute(attrs, "generationTool") ? attribute(attrs, "generationTool") : "";
    if (r.md.guid.empty()) return r.fail("fmiModelDescription has no guid");
    return;
  }
  if (r.depth == 2) {
    if (e == "CoSimulation") {
      CoSimulationInterface cs;
      const char* id = attribute(attrs, "modelIdentifier");
      if (id == nullptr || *id == '\0') return r.fail("<CoSimulation> has no modelIdentifier");
      cs.model_identifier = id;
      const char* variable = attribute(attrs, "canHandleVariableCommunicationStepSize");
      cs.can_handle_variable_step = variable != nullptr && std::strcmp(variable, "true") == 0;
      r.md.co_simulation = cs;
    } else if (e == "ModelExchange") {
      r.md.model_exchange = true;
    } else if (e == "DefaultExperiment") {
      double step = 0;
      if (const char* s = attribute(attrs, "stepSize")) {
        if (!parse_double(s, step) || !(step > 0)) return r.fail(std::string("DefaultExperiment stepSize \"") + s + "\" is not a positive number");
        r.md.default_step = step;
      }
    } else if (e == "ModelVariables") {
      r.in_variables = true;
    }
    return;
  }
  if (r.depth == 3 && e == "SimpleType") {
    r.simple_type = attribute(attrs, "name") ? attribute(attrs, "name") : "";
    return;
  }
  if (r.depth == 4 && !r.simple_type.empty() && e == "Real") {
    if (const char* unit = attribute(attrs, "unit")) r.type_units[r.simple_type] = unit;
    return;
  }
  if (r.in_variables && r.depth == 3 && e == "ScalarVariable") return start_variable(r, attrs);
  if (r.variable != nullptr && r.depth == 4) return start_type(r, e, attrs);
}

void XMLCALL on_end(void* data, const char* element) {
  Reader& r = *static_cast<Reader*>(data);
  const std::string e = element;
  if (r.depth == 3 && e == "ScalarVariable" && r.variable != nullptr) {
    if (!r.variable_typed) r.fail("ScalarVariable \"" + r.variable->name + "\" declares no type (Real, Integer, ...)");
    r.variable = nullptr;
  }
  if (r.depth == 3 && e == "SimpleType") r.simple_type.clear();
  if (r.depth == 2 && e == "ModelVariables") r.in_variables = false;
  --r.depth;
}

}  // namespace

ModelDescription parse_model_description(const std::string& xml, const std::string& origin) {
  std::unique_ptr<XML_ParserStruct, decltype(&XML_ParserFree)> parser(XML_ParserCreate(nullptr), &XML_ParserFree);
  if (!parser) throw std::runtime_error(origin + ": cannot create an XML parser");
  Reader r;
  r.parser = parser.get();
  r.origin = origin;
  XML_SetUserData(parser.get(), &r);
  XML_SetElementHandler(parser.get(), on_start, on_end);
  // r.variable points at md.variables.back(): nothing is pushed while a ScalarVariable is open.
  const XML_Status status = XML_Parse(parser.get(), xml.data(), static_cast<int>(xml.size()), XML_TRUE);
  if (!r.error.empty()) throw std::runtime_error(r.error);
  if (status != XML_STATUS_OK) {
    throw std::runtime_error(origin + ":" + std::to_string(XML_GetCurrentLineNumber(parser.get())) +
                             ": not well-formed XML: " + XML_ErrorString(XML_GetErrorCode(parser.get())));
  }
  if (!r.root_seen) throw std::runtime_error(origin + ": empty model description");
  return std::move(r.md);
}

}  // namespace rigdrive::fmu
