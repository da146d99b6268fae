#pragma once
// The SVR model file: plain text, one "key values..." per line, then the support vectors, so that
// Python or MATLAB can read it without this project's code. Version 1:
//
//   rigdrive-svr-model 1
//   kernel rbf|polynomial|linear
//   gamma <g>            (resolved: never the "auto" 0)
//   coef0 <c>
//   degree <k>
//   loss_norm 1|2|inf
//   C <C>
//   epsilon <eps>
//   inputs <n>
//   outputs <d>
//   support_vectors <m>
//   mean <n numbers>     input standardization: z = (x - mean) / scale
//   scale <n numbers>
//   bias <d numbers>
//   SV
//   <d numbers Gamma_i> <n numbers z_i>        m lines, z_i standardized
//
// psi(x) = sum_i Gamma_i k(z_i, (x - mean) / scale) + bias. Numbers are written with 17
// significant digits, so a model survives a round trip exactly.

#include "rigdrive/svr/model.hpp"

#include <iosfwd>
#include <string>

namespace rigdrive::svr {

void write_model(std::ostream& out, const Model& model);
void save_model(const std::string& path, const Model& model);
// Throws std::invalid_argument naming the source and line on anything malformed.
Model read_model(std::istream& in, const std::string& source);
Model load_model(const std::string& path);

}  // namespace rigdrive::svr
