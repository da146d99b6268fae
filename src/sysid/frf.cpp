#include "rigdrive/sysid/frf.hpp"

#include "rigdrive/signal/fft.hpp"
#include "rigdrive/signal/sample_rate.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

namespace rigdrive::sysid {

namespace {
[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("frf: " + what); }
}  // namespace

FrfEstimate estimate_h1(const signal::TimeHistory& drive, const signal::TimeHistory& response, const FrfOptions& o) {
  if (drive.samples() != response.samples()) bad("drive and response lengths differ");
  if (!signal::same_rate(drive, response)) {
    bad("drive and response sample rates differ: the drive runs at " +
        signal::describe_rates(drive, response.sample_rate(), "the response's"));
  }
  if (!(o.overlap >= 0.0 && o.overlap < 1.0)) bad("overlap must lie in [0, 1)");
  const Eigen::Index len = o.segment_length, n = drive.channels(), m = response.channels();
  if (len < 8) bad("segment length must be at least 8 samples");
  if (drive.samples() < len) {
    bad("record of " + std::to_string(drive.samples()) + " samples is shorter than one segment (" +
        std::to_string(len) + ")");
  }
  const auto step = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::floor(static_cast<double>(len) * (1.0 - o.overlap))));
  const Eigen::VectorXd w = signal::make_window(o.window, len);
  const Eigen::Index lines = len / 2 + 1;
  std::vector<Eigen::MatrixXcd> snn(static_cast<std::size_t>(lines), Eigen::MatrixXcd::Zero(n, n));
  std::vector<Eigen::MatrixXcd> srn(static_cast<std::size_t>(lines), Eigen::MatrixXcd::Zero(m, n));
  Eigen::MatrixXd srr = Eigen::MatrixXd::Zero(lines, m);
  FrfEstimate out;
  Eigen::MatrixXcd x(lines, n), y(lines, m);
  for (Eigen::Index start = 0; start + len <= drive.samples(); start += step) {
    for (Eigen::Index c = 0; c < n; ++c) {
      x.col(c) = signal::rfft(drive.data().col(c).segment(start, len).cwiseProduct(w), len);
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      y.col(j) = signal::rfft(response.data().col(j).segment(start, len).cwiseProduct(w), len);
    }
    for (Eigen::Index f = 0; f < lines; ++f) {
      snn[static_cast<std::size_t>(f)] += x.row(f).transpose() * x.row(f).conjugate();
      srn[static_cast<std::size_t>(f)] += y.row(f).transpose() * x.row(f).conjugate();
      srr.row(f) += y.row(f).cwiseAbs2();
    }
    ++out.segments;
  }
  out.frequency_hz = Eigen::VectorXd::LinSpaced(lines, 0.0, drive.sample_rate() / 2.0);
  if (len % 2 == 1) out.frequency_hz *= static_cast<double>(len - 1) / static_cast<double>(len);
  out.h1.resize(static_cast<std::size_t>(lines));
  out.coherence.resize(lines, m);
  out.ordinary_coherence.assign(static_cast<std::size_t>(m), Eigen::MatrixXd::Zero(lines, n));
  for (Eigen::Index f = 0; f < lines; ++f) {
    const auto& s = snn[static_cast<std::size_t>(f)];
    const auto& sr = srn[static_cast<std::size_t>(f)];
    // H1 = S_rn S_nn^-1; a line the drive did not excite gives a pseudo-inverse (zeros there).
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXcd> cod(s);
    const Eigen::MatrixXcd h = cod.solve(sr.adjoint()).adjoint();  // S_nn hermitian
    out.h1[static_cast<std::size_t>(f)] = h;
    for (Eigen::Index j = 0; j < m; ++j) {
      const double num = (h.row(j) * sr.row(j).adjoint())(0, 0).real();
      out.coherence(f, j) = srr(f, j) > 0.0 ? std::clamp(num / srr(f, j), 0.0, 1.0) : 0.0;
      for (Eigen::Index c = 0; c < n; ++c) {
        const double power = s(c, c).real() * srr(f, j);
        out.ordinary_coherence[static_cast<std::size_t>(j)](f, c) =
            power > 0.0 ? std::clamp(std::norm(sr(j, c)) / power, 0.0, 1.0) : 0.0;
      }
    }
  }
  return out;
}

std::vector<Eigen::MatrixXcd> invert_frf(const FrfEstimate& frf, const FrfOptions& o) {
  std::vector<Eigen::MatrixXcd> inv;
  inv.reserve(frf.h1.size());
  for (const auto& h : frf.h1) {
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(h, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    const double smax = s.size() ? s[0] : 0.0;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i) {
      if (o.inversion == FrfInversion::TruncatedSvd) {
        g[i] = s[i] > o.svd_relative_tolerance * smax && s[i] > 0.0 ? 1.0 / s[i] : 0.0;
      } else {
        const double d = s[i] * s[i] + o.tikhonov_lambda * smax * smax;
        g[i] = d > 0.0 ? s[i] / d : 0.0;
      }
    }
    inv.push_back(svd.matrixV() * g.cast<std::complex<double>>().asDiagonal() * svd.matrixU().adjoint());
  }
  return inv;
}

InverseFir frf_inverse_fir(const signal::TimeHistory& drive, const signal::TimeHistory& response, const FrfOptions& o) {
  if (o.kmin > o.kmax) bad("kmin above kmax");
  const Eigen::Index len = o.segment_length;
  if (o.kmax - o.kmin + 1 > len) bad("kmax - kmin + 1 taps exceed the segment length " + std::to_string(len));
  if (!(o.svd_relative_tolerance >= 0.0) || !(o.tikhonov_lambda >= 0.0)) bad("inversion parameters must be >= 0");
  const FrfEstimate frf = estimate_h1(drive, response, o);
  const auto inv = invert_frf(frf, o);
  const Eigen::Index n = drive.channels(), m = response.channels(), lines = len / 2 + 1;
  std::vector<Eigen::MatrixXd> taps(static_cast<std::size_t>(o.kmax - o.kmin + 1), Eigen::MatrixXd(n, m));
  Eigen::VectorXcd spec(lines);
  for (Eigen::Index c = 0; c < n; ++c) {
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index f = 0; f < lines; ++f) spec[f] = inv[static_cast<std::size_t>(f)](c, j);
      const Eigen::VectorXd h = signal::irfft(spec, len);  // circular: lag k at k mod len
      for (int k = o.kmin; k <= o.kmax; ++k) {
        const Eigen::Index idx = ((k % len) + len) % len;
        taps[static_cast<std::size_t>(k - o.kmin)](c, j) = h[idx];
      }
    }
  }
  InverseFir model(o.kmin, std::move(taps), drive.sample_rate());
  model.drive_channels() = drive.channel_infos();
  model.response_channels() = response.channel_infos();
  return model;
}

}  // namespace rigdrive::sysid
