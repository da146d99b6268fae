#pragma once
// The composite model on disk: one MAT v5 file that holds the whole CompositeInverse (paper:
// COMPOSITE MODELING), c = Hinv * a + psi(phi_a). It IS an inverse model file
// (sysid/model_file.hpp: rigdrive_format 'rigdrive.inverse_fir', Hinv, lags, channels, rate, fit)
// with psi_* variables added, so
//   - sysid::read_model_file and any linear-only reader still read Hinv from it (they ignore
//     variables they do not know);
//   - scipy.io.loadmat, MATLAB and Octave read all of it without this project's code;
//   - one file is the model: nothing can pair a psi with the wrong Hinv.
// A file without psi_format is a plain inverse model (psi not trained).
//
// psi variables, format "rigdrive.composite_psi" version 1 (MATLAB shapes; n drive channels,
// m response channels, T lags of psi's window, I = m T inputs, S support vectors):
//   psi_format          char    'rigdrive.composite_psi'
//   psi_format_version  1x1     1; a reader refuses versions it does not know
//   psi_description     char    one line saying how to evaluate psi (below)
//   psi_window          1x3     [first_lag last_lag stride] of psi's own regressor window
//   psi_lags            1xT     first_lag:stride:last_lag (redundant with psi_window, for readers)
//   psi_kernel          char    'rbf', 'polynomial' or 'linear'
//   psi_kernel_gamma    1x1     resolved (> 0; never LIBSVM's "auto")
//   psi_kernel_coef0    1x1     polynomial only
//   psi_kernel_degree   1x1     polynomial only
//   psi_loss_norm       1x1     p of the loss: 1, 2 or Inf
//   psi_C, psi_epsilon  1x1     the training parameters, for the record
//   psi_input_mean      Ix1     input standardization: z = (x - mean) ./ scale
//   psi_input_scale     Ix1     (> 0)
//   psi_support_vectors SxI     z_i, standardized
//   psi_coefficients    Sxn     Gamma_i, in units of the scaled target
//   psi_bias            nx1     b, in units of the scaled target
//   psi_target_scale    nx1     drive unit per scaled-target unit (RMS of the training residual)
//   psi_fit_*                   how psi was trained (PsiFit below; empty when unknown)
// Evaluating psi at sample k of a response a (samples x m, zero outside the record):
//   x(j*T + t) = a(k + psi_lags(t), j)     (j = 0..m-1, t = 0..T-1: channel-major, 0-based)
//   z = (x - psi_input_mean) ./ psi_input_scale
//   rbf: K_i = exp(-gamma ||psi_support_vectors(i,:) - z||^2); polynomial: (gamma s_i.z + coef0)^degree;
//   linear: s_i.z
//   psi(k) = (psi_coefficients' * K + psi_bias) .* psi_target_scale        (n drive values)
// and the composite drive is c(k) = sum_p Hinv(:,:,p) a(k - lags(p)) + psi(k). Note the signs: the
// linear part's lags are subtracted (a convolution), psi's window lags are added (a look-up).
//
// Every double is stored as its 8 bytes, so save(load(f)) holds exactly the numbers of f.

#include "rigdrive/control/composite.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace rigdrive::control {

inline constexpr const char* kPsiFormat = "rigdrive.composite_psi";
inline constexpr int kPsiFormatVersion = 1;

// How psi was trained: the record and the fit that matters, the drive residual left by the
// linear part alone vs by the composite model. Vectors are per drive channel, drive units;
// empty (0 values) when unknown, e.g. psi trained inside a campaign.
struct PsiFit {
  std::string record;                      // psi_fit_record: e.g. 'noise.drv + noise.rsp'
  Eigen::Index train_samples = 0;          // psi_fit_train_samples: record samples 0..train-1
  Eigen::Index holdout_samples = 0;        // psi_fit_holdout_samples: the record's end
  Eigen::Index points = 0;                 // psi_fit_points: SVR training points sampled from them
  double dual_objective = 0.0;             // psi_fit_dual_objective (minimized form)
  double gap = 0.0;                        // psi_fit_gap
  double seconds = 0.0;                    // psi_fit_seconds
  std::int64_t iterations = 0;             // psi_fit_iterations
  bool converged = false;                  // psi_fit_converged (0/1)
  Eigen::VectorXd linear_train_rms;        // psi_fit_linear_train_rms
  Eigen::VectorXd composite_train_rms;     // psi_fit_composite_train_rms
  Eigen::VectorXd linear_holdout_rms;      // psi_fit_linear_holdout_rms
  Eigen::VectorXd composite_holdout_rms;   // psi_fit_composite_holdout_rms
};

struct CompositeModelFile {
  sysid::ModelFile linear;           // Hinv, its channels, rate and identification fit
  std::optional<NonlinearPart> psi;  // empty: a plain inverse model file
  PsiFit psi_fit;                    // meaningful when psi is set
  int psi_format_version = kPsiFormatVersion;

  CompositeInverse inverse() const;
};

// The fields of the linear identification a ModelFile carries, as sysid writes them.
sysid::FitReport linear_fit_of(const sysid::ModelFile& linear);

// The file's bytes: the inverse model file sysid writes for (linear, linear_fit) with psi's
// variables added. `linear_fit` may be null (model made elsewhere: its fit fields stay empty);
// `psi` may be null (the bytes are then a plain inverse model file); `fit` may be null (the
// psi_fit_* variables are written empty). Throws std::invalid_argument when psi does not fit the
// linear part (input or output count) or holds a non-finite number.
std::vector<std::uint8_t> encode_composite_file(const sysid::InverseFir& linear, const sysid::FitReport* linear_fit,
                                                const NonlinearPart* psi, const PsiFit* fit);
// Writes atomically (temporary file + rename): a failed write leaves the old file or none. The
// campaign's psi_0 artifact is write_composite_file(dir / "composite.mat", ident.model,
// &ident.fit, &psi_0).
void write_composite_file(const std::string& path, const sysid::InverseFir& linear, const sysid::FitReport* linear_fit,
                          const NonlinearPart* psi, const PsiFit* fit = nullptr);
void write_composite_file(const std::string& path, const CompositeModelFile& file);
// Reads a composite file or a plain inverse model file. Throws std::runtime_error naming the file
// and the variable that is missing or malformed.
CompositeModelFile read_composite_file(const std::string& path);
CompositeModelFile decode_composite_file(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace rigdrive::control
