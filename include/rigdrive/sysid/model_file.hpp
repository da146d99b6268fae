#pragma once
// The inverse model on disk: a MATLAB level-5 MAT file (mat5.hpp) that MATLAB, Octave and
// scipy.io.loadmat open without this project's code.
//
// Format "rigdrive.inverse_fir", version 1. Variables (MATLAB shapes):
//   rigdrive_format   char    'rigdrive.inverse_fir'
//   format_version    1x1     1; a reader refuses versions it does not know
//   description       char    one line saying how to apply the model (below)
//   Hinv              n x m x r  Hinv(c, j, p) = tap from response j to drive c at lag kmin+p-1,
//                             drive unit per response unit
//   lags              1 x r   kmin..kmax
//   kmin, kmax        1x1
//   sample_rate_hz    1x1
//   drive_names, drive_units, response_names, response_units
//                     char matrices, one row per channel, padded with spaces
//   drive_scale       n x 1   RMS each drive channel was normalized by (gamma's units)
//   response_scale    m x 1
//   regularizer       char    e.g. 'decay (mu=0.1, k_s=400 -> k_c=173.7)'
//   gamma             1x1     on the normalized problem
//   gamma_from_gcv    1x1     1 if chosen by generalized cross-validation
//   train_samples, holdout_samples  1x1
//   train_mse         n x 1   per drive channel, drive unit^2
//   holdout_mse       n x 1   (0 x 1 without a held-out part)
//   created_by        char    'rigdrive <version>'
// Applying it: c(k) = sum_{p=1}^{r} Hinv(:, :, p) * a(k - lags(p)), a = 0 outside the record.
// In Python: m = scipy.io.loadmat(f); m['Hinv'][:, :, p] is the n x m tap at m['lags'][0, p].

#include "rigdrive/sysid/identify.hpp"
#include "rigdrive/sysid/inverse_fir.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rigdrive::sysid {

inline constexpr const char* kModelFormat = "rigdrive.inverse_fir";
inline constexpr int kModelFormatVersion = 1;

struct ModelFile {
  InverseFir model;
  int format_version = kModelFormatVersion;
  std::string regularizer;
  double gamma = 0.0;
  bool gamma_from_gcv = false;
  Eigen::Index train_samples = 0;
  Eigen::Index holdout_samples = 0;
  Eigen::VectorXd train_mse;
  Eigen::VectorXd holdout_mse;
  std::string created_by;
};

// The file's bytes; `fit` may be null (model made elsewhere: the fit fields stay empty).
std::vector<std::uint8_t> encode_model_file(const InverseFir& model, const FitReport* fit);
// Writes atomically (temporary file + rename): a failed write leaves no half model behind.
void write_model_file(const std::string& path, const InverseFir& model, const FitReport* fit = nullptr);
// Throws std::runtime_error naming the file and the variable that is missing or malformed.
ModelFile read_model_file(const std::string& path);
ModelFile decode_model_file(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace rigdrive::sysid
