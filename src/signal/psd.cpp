#include "rigdrive/signal/psd.hpp"

#include "rigdrive/signal/fft.hpp"

#include <stdexcept>

namespace rigdrive::signal {

Spectrum welch_psd(const Eigen::Ref<const Eigen::MatrixXd>& x, double fs, const WelchOptions& opt) {
  if (x.rows() < 2) throw std::invalid_argument("Welch PSD: the record needs at least 2 samples");
  if (!(opt.overlap >= 0.0 && opt.overlap < 1.0)) throw std::invalid_argument("Welch PSD: overlap must be in [0, 1)");
  if (!(fs > 0.0)) throw std::invalid_argument("Welch PSD: sample rate must be positive");
  const Eigen::Index nseg = std::max<Eigen::Index>(2, std::min(opt.segment_length, x.rows()));
  const auto noverlap = static_cast<Eigen::Index>(opt.overlap * static_cast<double>(nseg));
  const Eigen::Index step = std::max<Eigen::Index>(1, nseg - noverlap);
  const Eigen::VectorXd w = make_window(opt.window, nseg);
  const double scale = 1.0 / (fs * w.squaredNorm());
  const Eigen::Index lines = nseg / 2 + 1;

  Spectrum s;
  s.frequency_hz = Eigen::VectorXd::LinSpaced(lines, 0.0, fs * static_cast<double>(lines - 1) / static_cast<double>(nseg));
  s.psd = Eigen::MatrixXd::Zero(lines, x.cols());
  Eigen::Index segments = 0;
  for (Eigen::Index start = 0; start + nseg <= x.rows(); start += step) {
    ++segments;
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      const Eigen::VectorXd seg = x.col(c).segment(start, nseg).cwiseProduct(w);
      const Eigen::VectorXcd f = rfft(seg, nseg);
      s.psd.col(c) += f.cwiseAbs2();
    }
  }
  s.psd *= scale / static_cast<double>(segments);
  // One-sided: double every line but DC and (for even lengths) Nyquist.
  const Eigen::Index last = (nseg % 2 == 0) ? lines - 1 : lines;
  s.psd.middleRows(1, last - 1) *= 2.0;
  return s;
}

Spectrum welch_psd(const TimeHistory& th, const WelchOptions& opt) { return welch_psd(th.data(), th.sample_rate(), opt); }

}  // namespace rigdrive::signal
