// A campaign takes a noise drive and a target written by another tool (DELTA_T at MTS's 7
// digits) as the rig's rate, with resample = false, and runs at the rig's exact rate from there;
// a target 0.1 % off is refused, both rates printed so that they differ; so is a 1-sample target.
#include "campaign_test_support.hpp"

#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rpc3_records.hpp"

#include <gtest/gtest.h>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

namespace {

// `h` written to `path` as a 7-digit tool writes it: DELTA_T replaced by `delta_t`.
void write_with_delta_t(const fs::path& path, const signal::TimeHistory& h, io::Rpc3TimeType type,
                        const std::string& delta_t) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = type;
  o.date = "";
  std::vector<std::uint8_t> bytes = io::encode_rpc3(h, o);
  test::rpc3_set_value(bytes, "DELTA_T", delta_t);
  io::write_file_atomically(path.string(), bytes);
}

std::string campaign_with_files() {
  std::string text = small_campaign("[target]\nfile = \"desired.rsp\"\nresample = false\n", R"(["linear"])", 1);
  const std::string generated = "[excitation]\nduration_s = 30.0\n";
  text.replace(text.find(generated), generated.size(), "[excitation]\nfile = \"noise.drv\"\n");
  return text;
}

}  // namespace

TEST(CampaignRates, SevenDigitFilesRunAtTheRigsRateAndATenthOfAPercentOffIsRefused) {
  const fs::path dir = fresh_dir("rates");
  campaign::OfflineRig offline(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  ASSERT_EQ(offline.sample_rate(), 204.8);
  signal::ExcitationSpec noise;
  noise.duration_s = 30.0;
  noise.shape = signal::ExcitationShape::FlatVelocity;
  write_with_delta_t(dir / "noise.drv", signal::generate_excitation(noise), io::Rpc3TimeType::Drive, "4.882812E-03");
  campaign::RoadSpec road;
  road.duration_s = 6.0;
  const signal::TimeHistory target = campaign::road_target(offline, road);
  write_with_delta_t(dir / "desired.rsp", target, io::Rpc3TimeType::Response, "4.882813E-03");

  const FinishedCampaign run = run_campaign_in(dir, campaign_with_files());
  EXPECT_EQ(run.log.find("resampled"), std::string::npos) << run.log;
  // What the campaign keeps and plays is at the rig's rate, exactly.
  const io::Rpc3File kept = io::read_rpc3((run.spec.directory / "noise.drv").string());
  EXPECT_EQ(kept.header.get("DELTA_T"), "4.8828125E-03");
  EXPECT_EQ(kept.history.sample_rate(), 204.8);
  EXPECT_GE(campaign::read_journal(run.spec.directory).size(), 2u);

  write_with_delta_t(dir / "desired.rsp", target, io::Rpc3TimeType::Response, "4.887700E-03");
  auto spec = spec_in(dir, campaign_with_files());
  campaign::prepare_campaign_directory(spec, true);
  std::ostringstream log;
  try {
    campaign::run_campaign(spec, *run.rig, log);
    FAIL() << "a target 0.1 % off the rig's rate with resample = false must be refused";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("204.595 Hz"), std::string::npos) << m;
    EXPECT_NE(m.find("the rig's rate 204.8 Hz"), std::string::npos) << m;
  }

  // A 1-sample target (it once reached signal::rfft through band_pass and died with SIGSEGV).
  write_with_delta_t(dir / "desired.rsp", target.segment(0, 1), io::Rpc3TimeType::Response, "4.8828125E-03");
  spec = spec_in(dir, campaign_with_files());
  campaign::prepare_campaign_directory(spec, true);
  try {
    campaign::run_campaign(spec, *run.rig, log);
    FAIL() << "a 1-sample target must be refused";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("desired.rsp: the target holds 1 sample(s)"), std::string::npos) << e.what();
  }
}

TEST(CampaignSpec, AStrategyListedTwiceIsRefusedNamingTheKey) {
  const std::string e = error_of(small_campaign("[target.road]\nduration_s = 6.0\n", R"(["linear", "linear"])"));
  EXPECT_NE(e.find("iteration.strategies"), std::string::npos) << e;
  EXPECT_NE(e.find("strategy \"linear\" is listed twice"), std::string::npos) << e;
}
