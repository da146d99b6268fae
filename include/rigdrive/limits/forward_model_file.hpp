#pragma once
// The forward model on disk: a MATLAB level-5 MAT file (sysid/mat5.hpp), like the inverse model
// file (sysid/model_file.hpp) but with its own format marker, so that neither is ever taken for
// the other: the inverse maps responses to drives, the forward model drives to responses, and
// applying one as the other would give a drive of the wrong units and no warning.
//
// Format "rigdrive.forward_fir", version 1. Variables (MATLAB shapes):
//   rigdrive_format   char    'rigdrive.forward_fir'
//   format_version    1x1     1; a reader refuses versions it does not know
//   description       char    one line saying how to apply the model (below)
//   H                 m x n x (K+1)  H(j, c, i+1) = tap from drive c to response j at lag i,
//                             response unit per drive unit
//   lags              1 x (K+1)  0..K
//   max_lag           1x1     K
//   sample_rate_hz    1x1
//   drive_names, drive_units, response_names, response_units
//                     char matrices, one row per channel, padded with spaces
//   regularizer       char    of the identification (empty: made elsewhere)
//   gamma, gamma_from_gcv, train_samples, holdout_samples   1x1
//   train_error_ratio, holdout_error_ratio   m x 1  RMS(H*c - y) / RMS(y) per response channel
//                             (0 x 1 when unknown / without a held-out part)
//   created_by        char    'rigdrive <version>'
// Applying it: y(k) = sum_{i=0}^{K} H(:, :, i+1) * c(k - i), c = 0 before the record.
// In Python: f = scipy.io.loadmat(path); f['H'][:, :, i] is the m x n tap at lag i.

#include "rigdrive/limits/forward_model.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rigdrive::limits {

inline constexpr const char* kForwardModelFormat = "rigdrive.forward_fir";
inline constexpr int kForwardModelFormatVersion = 1;

struct ForwardModelFile {
  ForwardModel model;
  int format_version = kForwardModelFormatVersion;
  // What the file says of the identification: regularizer, gamma, gamma_from_gcv, train and
  // held-out sample counts and error ratios (the other FitReport fields are not stored).
  sysid::FitReport fit;
  std::string created_by;
};

// The file's bytes; `fit` may be null (a model made elsewhere: the fit fields stay empty).
std::vector<std::uint8_t> encode_forward_model_file(const ForwardModel& model, const sysid::FitReport* fit);
// Writes atomically (temporary file + rename): a failed write leaves no half model behind.
void write_forward_model_file(const std::string& path, const ForwardModel& model, const sysid::FitReport* fit = nullptr);
// Throws std::runtime_error naming the file and what is wrong: not a MAT file, an inverse model
// file (says so, and how to make a forward one), another format, a version it does not know, a
// variable missing or malformed.
ForwardModelFile read_forward_model_file(const std::string& path);
ForwardModelFile decode_forward_model_file(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace rigdrive::limits
