#include "rigdrive/signal/fft.hpp"

#include <unsupported/Eigen/FFT>

#include <stdexcept>
#include <string>
#include <vector>

namespace rigdrive::signal {

Eigen::Index fast_fft_size(Eigen::Index n) {
  if (n <= 1) return 1;
  for (Eigen::Index m = n;; ++m) {
    Eigen::Index r = m;
    for (Eigen::Index p : {2, 3, 5}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

Eigen::VectorXcd rfft(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Index nfft) {
  // KISS FFT's half spectrum has nothing to work with below 2 points (a 1-point record crashed it).
  if (nfft < 2) throw std::invalid_argument("rfft: a transform of " + std::to_string(nfft) + " points; at least 2 needed");
  std::vector<double> in(static_cast<std::size_t>(nfft), 0.0);
  const Eigen::Index n = std::min(nfft, x.size());
  for (Eigen::Index i = 0; i < n; ++i) in[static_cast<std::size_t>(i)] = x[i];
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<std::complex<double>> out;
  fft.fwd(out, in);
  Eigen::VectorXcd result(nfft / 2 + 1);
  for (Eigen::Index k = 0; k < result.size(); ++k) result[k] = out[static_cast<std::size_t>(k)];
  return result;
}

Eigen::VectorXd irfft(const Eigen::Ref<const Eigen::VectorXcd>& spectrum, Eigen::Index nfft) {
  if (nfft < 2) throw std::invalid_argument("irfft: a transform of " + std::to_string(nfft) + " points; at least 2 needed");
  if (spectrum.size() != nfft / 2 + 1) throw std::invalid_argument("irfft: spectrum length must be nfft/2 + 1");
  std::vector<std::complex<double>> in(spectrum.data(), spectrum.data() + spectrum.size());
  Eigen::FFT<double> fft;
  fft.SetFlag(Eigen::FFT<double>::HalfSpectrum);
  std::vector<double> out;
  fft.inv(out, in, static_cast<std::size_t>(nfft));
  return Eigen::Map<const Eigen::VectorXd>(out.data(), static_cast<Eigen::Index>(out.size()));
}

}  // namespace rigdrive::signal
