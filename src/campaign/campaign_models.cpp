// Steps 1-4 of a campaign (campaign_steps.hpp): the noise play and the models made from it.
#include "campaign_steps.hpp"

#include "coherence_warning.hpp"

#include "rigdrive/campaign/noise_sizing.hpp"
#include "rigdrive/control/composite_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/limits/forward_model_file.hpp"
#include "rigdrive/signal/sample_rate.hpp"
#include "rigdrive/sysid/model_file.hpp"

#include <algorithm>
#include <stdexcept>

namespace rigdrive::campaign {

NoiseRun play_noise(CampaignRun& run, const DriveLimits& limits) {
  const CampaignSpec& spec = run.spec;
  JournaledRig& rig = run.rig;
  NoiseRun out;
  signal::TimeHistory& noise = out.drive;
  if (!spec.excitation.file.empty()) {
    noise = io::read_rpc3(spec.excitation.file.string()).history;
    if (noise.channels() != rig.drive_channels()) {
      throw std::runtime_error(spec.excitation.file.string() + ": " + std::to_string(noise.channels()) +
                               " channels, the rig has " + std::to_string(rig.drive_channels()) + " actuators");
    }
    if (!signal::same_rate(noise, rig.sample_rate())) {
      throw std::runtime_error(spec.excitation.file.string() + ": sampled at " +
                               signal::describe_rates(noise, rig.sample_rate(), "the rig's rate") +
                               " (a drive is never resampled silently)");
    }
    noise.set_sample_rate(rig.sample_rate());
  } else {
    signal::ExcitationSpec s = spec.excitation.spec;
    s.channels = rig.drive_channels();
    s.sample_rate_hz = rig.sample_rate();
    CampaignNoise sized = campaign_noise(s, spec.excitation, limits.rig_limits());
    noise = std::move(sized.noise);
    if (!sized.note.empty()) run.progress.say(sized.note);
  }
  io::write_rpc3(run.file("noise.drv"), noise, artifact_options(io::Rpc3TimeType::Drive));
  run.progress.say(format("step 1/%d excitation: %lld samples x %lld channels, %.0f s", campaign_steps,
                          static_cast<long long>(noise.samples()), static_cast<long long>(noise.channels()), noise.duration()));
  if (auto why = limits.refusal(noise)) {
    throw control::DriveRefused("the noise drive: " + *why + " (lower excitation.end_level or f_high_hz)");
  }
  rig.label_next("noise");
  const bool replayed = rig.replaying();
  out.response = rig.play(noise);
  io::write_rpc3(run.file("noise.rsp"), out.response, artifact_options(io::Rpc3TimeType::Response));
  run.progress.say(format("step 2/%d noise played%s", campaign_steps, replayed ? " (from the journal)" : ""));
  return out;
}

Models identify(CampaignRun& run, const NoiseRun& noise, bool with_forward) {
  const CampaignSpec& spec = run.spec;
  Progress& p = run.progress;
  sysid::IdentifyOptions id;
  id.kmin = spec.identification.kmin;
  id.kmax = spec.identification.kmax;
  id.regularizer = spec.identification.regularizer;
  id.gamma = spec.identification.gamma;
  id.auto_gamma = spec.identification.auto_gamma;
  id.holdout_fraction = spec.identification.holdout;
  Models m{.hinv = sysid::identify_inverse_fir(noise.drive, noise.response, id), .frf = {}, .coherence = {}, .forward = {},
           .forward_solve = {}};
  const sysid::Identification& ident = m.hinv;
  sysid::write_model_file(run.file("hinv.mat"), ident.model, &ident.fit);
  p.say(format("step 3/%d Hinv identified: k = %d..%d, %s, gamma %g%s; drive MSE train %.4g, held-out %.4g", campaign_steps,
               id.kmin, id.kmax, ident.fit.regularizer.c_str(), ident.fit.gamma, ident.fit.gamma_from_gcv ? " (GCV)" : "",
               ident.fit.train_mse.mean(), ident.fit.holdout_mse.size() ? ident.fit.holdout_mse.mean() : 0.0));
  if (spec.identification.frf) {
    sysid::FrfOptions frf;
    frf.segment_length = spec.identification.frf_segment;
    frf.kmin = -spec.identification.frf_segment / 2;
    frf.kmax = spec.identification.frf_segment / 2 - 1;
    m.frf = sysid::frf_inverse_fir(noise.drive, noise.response, frf);
    sysid::write_model_file(run.file("hinv_frf.mat"), m.frf);
    p.say(format("        FRF baseline: H1 by Welch (%d-sample segments), SVD-truncated inverse", spec.identification.frf_segment));
  } else {
    m.frf = ident.model;  // plotted beside itself: there is no baseline
  }
  m.coherence = noise_coherence(noise.drive, noise.response, spec.identification.frf_segment);
  for (const std::string& w : coherence_warnings(m.coherence, noise.response, spec.iteration.band_low_hz, spec.iteration.band_high_hz)) {
    p.say("        warning: " + w);
  }

  // The forward model H, from the same noise play, when a strategy or the limit policy solves
  // drives through it.
  m.forward_solve.lambda = spec.forward.lambda;
  m.forward_solve.difference_order = spec.forward.difference_order;
  // Long records in 30 s windows (5 s look-ahead, seamless: limits/drive_solve.hpp): the banded
  // factor's memory stays that of 35 s whatever the target's length.
  m.forward_solve.window_s = 30.0;
  if (with_forward) {
    limits::ForwardOptions fo;
    fo.max_lag = spec.forward.taps.value_or(std::max(20, spec.identification.kmax));
    fo.regularizer = spec.identification.regularizer;
    fo.gamma = spec.forward.gamma.value_or(spec.identification.gamma);
    fo.auto_gamma = spec.forward.auto_gamma || (!spec.forward.gamma && spec.identification.auto_gamma);
    fo.holdout_fraction = spec.identification.holdout;
    const limits::ForwardIdentification fid = limits::identify_forward_fir(noise.drive, noise.response, fo);
    m.forward = fid.model;
    limits::write_forward_model_file(run.file("forward.mat"), fid.model, &fid.fit);
    const Eigen::VectorXd& fit_ratio = fid.fit.holdout_error_ratio.size() ? fid.fit.holdout_error_ratio : fid.fit.train_error_ratio;
    p.say(format("        forward model H identified: k = 0..%d, gamma %g%s; response error ratio %s %s", fo.max_lag,
                 fid.fit.gamma, fid.fit.gamma_from_gcv ? " (GCV)" : "", fid.fit.holdout_error_ratio.size() ? "held-out" : "train",
                 m_text(fit_ratio).c_str()));
  }
  return m;
}

Psi train_psi(CampaignRun& run, const Models& models, const NoiseRun& noise, bool needed) {
  const CampaignSpec& spec = run.spec;
  control::NonlinearOptions nl;
  nl.window = spec.nonlinear.window;
  nl.svr.C = spec.nonlinear.C;
  nl.svr.epsilon = spec.nonlinear.epsilon;
  nl.points_per_record = static_cast<Eigen::Index>(spec.nonlinear.points_per_record);
  nl.max_points = static_cast<Eigen::Index>(spec.nonlinear.max_points);
  nl.residual_focus = spec.nonlinear.residual_focus;
  nl.select.enabled = spec.nonlinear.select;
  Psi psi{control::TrainingSet(nl), control::CompositeInverse(models.hinv.model)};
  if (!needed) {
    run.progress.say(format("step 4/%d psi_0 not needed by the strategies", campaign_steps));
    return psi;
  }
  psi.d0.add_record(models.hinv.model, noise.drive, noise.response, true);
  psi.composite.set_nonlinear(psi.d0.train([&](const std::string& s) { run.progress.say("        psi_0: " + s); }));
  // Hinv and psi_0 in one file (control/composite_file.hpp): what `rigdrive train` writes, so
  // the campaign's composite model can be shown, retrained or evaluated outside it.
  control::write_composite_file(run.file("composite.mat"), models.hinv.model, &models.hinv.fit, &*psi.composite.nonlinear());
  run.progress.say(format("step 4/%d psi_0 trained on %lld points (window %s), written with Hinv to composite.mat", campaign_steps,
                          static_cast<long long>(psi.d0.size()), nl.window.describe().c_str()));
  return psi;
}

}  // namespace rigdrive::campaign
