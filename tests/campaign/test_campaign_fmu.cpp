// A campaign against a vehicle model exported as an FMU: the trailer plant of rigdrive-sim as an
// FMI 2.0 co-simulation FMU (built by tests/fmu/tests.cmake) must give the campaign the offline
// trailer's responses, so the whole campaign comes out as it does on the offline rig; it is
// journaled and resumes like any other.
#include "campaign_test_support.hpp"

#include "rigdrive/campaign/campaign.hpp"
#include "rigdrive/campaign/fmu_rig.hpp"
#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/sim/trailer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using namespace rigdrive;
using namespace rigdrive::campaign::testing;
namespace fs = std::filesystem;

namespace {

const std::string trailer_fmu = std::string(RIGDRIVE_TEST_FMU_DIR) + "/trailer.fmu";

std::string fmu_rig(const std::string& extra = "") {
  return "[rig]\nkind = \"fmu\"\nfmu = \"" + trailer_fmu + "\"\n" + extra;
}

}  // namespace

TEST(CampaignFmu, TheRigSectionNamesTheFmuItsChannelsAndParameters) {
  const auto spec = campaign::parse_campaign_spec(
      "[rig]\nkind = \"fmu\"\nfmu = \"models/trailer.fmu\"\ninputs = [\"ACT_L\", \"ACT_R\"]\noutputs = [\"SPINDLE_L_AZ\"]\n"
      "sample_rate_hz = 204.8\nsteps_per_tick = 4\n[rig.parameters]\nbody_mass = 650.0\nsubsteps = 3\n",
      "c.toml", "/data/rig");
  EXPECT_EQ(spec.rig.kind, campaign::RigKind::fmu);
  EXPECT_EQ(spec.rig.fmu, fs::path("/data/rig/models/trailer.fmu"));
  EXPECT_EQ(spec.rig.fmu_setup.inputs, (std::vector<std::string>{"ACT_L", "ACT_R"}));
  EXPECT_EQ(spec.rig.fmu_setup.outputs, (std::vector<std::string>{"SPINDLE_L_AZ"}));
  EXPECT_EQ(spec.rig.fmu_setup.steps_per_tick, 4);
  ASSERT_EQ(spec.rig.fmu_setup.parameters.size(), 2u);
  EXPECT_EQ(spec.rig.fmu_setup.parameters[0], (std::pair<std::string, double>{"body_mass", 650.0}));

  const auto dotted = campaign::parse_campaign_spec(
      "[rig]\nkind = \"fmu\"\nfmu = \"v.fmu\"\n[rig.parameters]\n\"chassis.mass\" = 1450.0\n", "c.toml", "/data");
  ASSERT_EQ(dotted.rig.fmu_setup.parameters.size(), 1u);
  EXPECT_EQ(dotted.rig.fmu_setup.parameters[0].first, "chassis.mass");
  EXPECT_NE(error_of("[rig]\nkind = \"fmu\"\nfmu = \"v.fmu\"\n[rig.parameters]\nchassis.mass = 1450.0\n")
                .find("key 'rig.parameters.chassis': is a table: quote a parameter name with dots"),
            std::string::npos);
  EXPECT_NE(error_of("[rig]\nkind = \"fmu\"\n").find("key 'rig.fmu': kind = \"fmu\" needs the FMU file"), std::string::npos);
  EXPECT_NE(error_of("[rig]\nkind = \"offline\"\nsteps_per_tick = 2\n").find("c.toml:3: key 'rig.steps_per_tick': is for kind = \"fmu\""),
            std::string::npos);
  EXPECT_NE(error_of("[rig]\nkind = \"fmu\"\nfmu = \"a.fmu\"\nplant = \"trailer\"\n").find("key 'rig.plant': is not for kind = \"fmu\""),
            std::string::npos);
  EXPECT_NE(error_of("[rig]\nkind = \"fmu\"\nfmu = \"a.fmu\"\n[rig.parameters]\nbody_mass = \"heavy\"\n")
                .find("c.toml:5: key 'rig.parameters.body_mass': must be a number"),
            std::string::npos);
}

TEST(CampaignFmu, TheFmuRigPlaysTheOfflineTrailersResponses) {
  const fs::path dir = fresh_dir("fmu-rig");
  const auto prepared = prepare_campaign_in(dir, fmu_rig() + small_campaign());
  ASSERT_EQ(prepared.rig->drive_channels(), 2);
  EXPECT_NE(prepared.rig->describe().find("FMU trailer.fmu"), std::string::npos);
  signal::ExcitationSpec s;
  s.channels = 2;
  s.sample_rate_hz = 204.8;
  s.duration_s = 20;
  const signal::TimeHistory noise = signal::generate_excitation(s);
  campaign::OfflineRig offline(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  const signal::TimeHistory expected = offline.play(noise);
  const signal::TimeHistory got = prepared.rig->play(noise);
  ASSERT_EQ(got.samples(), expected.samples());
  EXPECT_EQ(got.info(0).name, "SPINDLE_L_AZ");
  EXPECT_GT(expected.data().cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LE((got.data() - expected.data()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(CampaignFmu, TargetAndNoiseFilesNamedAfterTheFmusVariablesChooseTheChannels) {
  const fs::path dir = fresh_dir("fmu-names");
  const auto write = [&](const std::string& file, std::vector<signal::ChannelInfo> names) {
    io::Rpc3WriteOptions o;
    o.floating_point = true;
    io::write_rpc3((dir / file).string(), signal::TimeHistory(std::move(names), 204.8, Eigen::MatrixXd::Zero(2048, 2)), o);
  };
  write("target.rsp", {{"SPINDLE_R_AZ", "m/s^2"}, {"SPINDLE_L_AZ", "m/s^2"}});
  write("noise.drv", {{"ACT_R", "m"}, {"ACT_L", "m"}});
  write("other.rsp", {{"LF_Z", "m/s^2"}, {"SPINDLE_L_AZ", "m/s^2"}});
  const auto rig_of = [&](const std::string& text) {
    const auto prepared = prepare_campaign_in(dir, text);
    return dynamic_cast<const campaign::FmuRig&>(*prepared.rig).player().output_channels()[0].name + " " +
           dynamic_cast<const campaign::FmuRig&>(*prepared.rig).player().input_channels()[0].name;
  };
  EXPECT_EQ(rig_of(fmu_rig() + "[excitation]\nfile = \"noise.drv\"\n[target]\nfile = \"target.rsp\"\n"), "SPINDLE_R_AZ ACT_R");
  // A name that is not an output of the FMU: all its outputs, in its order.
  EXPECT_EQ(rig_of(fmu_rig() + "[target]\nfile = \"other.rsp\"\n"), "SPINDLE_L_AZ ACT_L");
  // Named in [rig]: those, whatever the files say.
  EXPECT_EQ(rig_of(fmu_rig("outputs = [\"SPINDLE_L_AZ\", \"SPINDLE_R_AZ\"]\n") + "[target]\nfile = \"target.rsp\"\n"),
            "SPINDLE_L_AZ ACT_L");
}

TEST(CampaignFmu, ACampaignOnTheFmuComesOutAsOnTheOfflineRigAndResumesFromItsJournal) {
  const fs::path fmu_dir = fresh_dir("fmu-campaign"), offline_dir = fresh_dir("fmu-campaign-offline");
  const auto on_fmu = run_campaign_in(fmu_dir, fmu_rig() + small_campaign());
  const auto offline = run_campaign_in(offline_dir, "[rig]\nkind = \"offline\"\nplant = \"trailer\"\n" + small_campaign());
  EXPECT_GE(on_fmu.outcome.plays_played, 4);
  EXPECT_EQ(on_fmu.outcome.plays_played, offline.outcome.plays_played);
  EXPECT_EQ(io::read_file_bytes((on_fmu.spec.directory / "iterations.csv").string()),
            io::read_file_bytes((offline.spec.directory / "iterations.csv").string()));
  EXPECT_NE(on_fmu.log.find("on FMU trailer.fmu"), std::string::npos) << on_fmu.log;

  EXPECT_NE(campaign::prepare_campaign_directory(on_fmu.spec, false).find("resuming"), std::string::npos);
  std::ostringstream again;
  const auto second = campaign::run_campaign(on_fmu.spec, *on_fmu.rig, again);
  EXPECT_EQ(second.plays_played, 0) << again.str();
  EXPECT_EQ(second.plays_replayed, on_fmu.outcome.plays_played);
  EXPECT_EQ(dynamic_cast<campaign::FmuRig&>(*on_fmu.rig).plays(), on_fmu.outcome.plays_played);
}
