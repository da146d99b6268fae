#pragma once
// What the campaign tests all do: start a campaign from its file as `rigdrive campaign run`
// does (write campaign.toml, read it back, prepare the directory, make the rig it names), run it,
// and ask the strict reader what it says of a bad campaign file.

#include "rigdrive/campaign/campaign.hpp"

#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

namespace rigdrive::campaign::testing {

// A campaign small enough for a unit test on the offline trailer: 30 s of noise, Hinv on lags
// -20..60, psi_0 from at most 600 points, the target `extra_target` (a 6 s road unless given),
// then `strategies`, each iterated `max_iterations` times. Tables after [iteration] may be appended.
inline std::string small_campaign(const std::string& extra_target = "[target.road]\nduration_s = 6.0\n",
                                  const std::string& strategies = R"(["linear", "observe-adapt-diff"])",
                                  int max_iterations = 2) {
  return R"([campaign]
name = "small"
directory = "run"
[excitation]
duration_s = 30.0
[identification]
kmin = -20
kmax = 60
[nonlinear]
points_per_record = 150
max_points = 600
)" + extra_target +
         "[iteration]\nstrategies = " + strategies + "\nmax_iterations = " + std::to_string(max_iterations) +
         "\ntau = 0.001\n";
}

// An empty directory of the test's own, rigdrive-campaign-<name> under the test temp dir.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / ("rigdrive-campaign-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// `text` written as dir/campaign.toml and read back: paths in it are relative to `dir`.
inline CampaignSpec spec_in(const std::filesystem::path& dir, const std::string& text) {
  std::ofstream(dir / "campaign.toml") << text;
  return load_campaign_spec(dir / "campaign.toml");
}

// What the strict reader says of a campaign file named c.toml ("" when it takes it).
inline std::string error_of(const std::string& text) {
  try {
    parse_campaign_spec(text, "c.toml", "/tmp");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// The error of `text` must start at the file and line and name the key ("c.toml:3: key
// 'frequency_wls.lambda'"), and say `why` when given.
inline void expect_refused(const std::string& text, const std::string& where_and_key, const std::string& why = "") {
  const std::string e = error_of(text);
  EXPECT_EQ(e.rfind("c.toml:" + where_and_key, 0), 0u) << text << "\n-> " << e;
  if (!why.empty()) {
    EXPECT_NE(e.find(why), std::string::npos) << text << "\n-> " << e;
  }
}

// A campaign ready for its first play: its file read, its directory prepared for a fresh start
// (a directory with another campaign's plays is refused), its rig made.
struct PreparedCampaign {
  CampaignSpec spec;
  std::unique_ptr<control::Rig> rig;
};

inline PreparedCampaign prepare_campaign_in(const std::filesystem::path& dir, const std::string& text) {
  PreparedCampaign out{spec_in(dir, text), nullptr};
  prepare_campaign_directory(out.spec, false);
  out.rig = make_rig(out.spec.rig);
  return out;
}

// The same campaign run to its end; the rig stays, for a second run on it.
struct FinishedCampaign {
  CampaignSpec spec;
  std::unique_ptr<control::Rig> rig;
  std::string log;  // the progress lines and m_i tables run_campaign printed
  CampaignOutcome outcome;
};

inline FinishedCampaign run_campaign_in(const std::filesystem::path& dir, const std::string& text) {
  PreparedCampaign prepared = prepare_campaign_in(dir, text);
  std::ostringstream log;
  CampaignOutcome outcome = run_campaign(prepared.spec, *prepared.rig, log);
  return {std::move(prepared.spec), std::move(prepared.rig), log.str(), std::move(outcome)};
}

}  // namespace rigdrive::campaign::testing
