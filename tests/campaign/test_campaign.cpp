#include "rigdrive/campaign/demo.hpp"
#include "rigdrive/campaign/offline_rig.hpp"
#include "rigdrive/campaign/road_target.hpp"
#include "rigdrive/campaign/svg_plot.hpp"
#include "rigdrive/control/composite.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/signal/excitation.hpp"
#include "rigdrive/sim/trailer.hpp"
#include "rigdrive/sysid/identify.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace rigdrive;

TEST(OfflineRig, SameDriveSameResponseAndShapesChecked) {
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  signal::ExcitationSpec s;
  s.duration_s = 5.0;
  const signal::TimeHistory drive = signal::generate_excitation(s);
  const signal::TimeHistory a = rig.play(drive), b = rig.play(drive);
  EXPECT_EQ(rig.plays(), 2);
  EXPECT_TRUE((a.data().array() == b.data().array()).all());
  EXPECT_GT(a.data().norm(), 0.0);
  EXPECT_THROW(rig.play(drive.select_channels({0})), std::invalid_argument);
}

TEST(RoadTarget, LiftsTheTiresOfTheNonlinearTrailer) {
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  campaign::RoadSpec road;
  road.duration_s = 20.0;
  const signal::TimeHistory a = campaign::road_target(rig, road);
  EXPECT_EQ(a.samples(), 4096);
  EXPECT_GT(rig.liftoff_substeps_last_play(), 0) << "the target should be strong enough to lift a tire";
}

TEST(TrainingSet, StaysBoundedAndKeepsTheIdentificationRecord) {
  campaign::OfflineRig rig(std::make_unique<sim::TrailerAxle>(sim::TrailerParams{}));
  signal::ExcitationSpec s;
  s.duration_s = 30.0;
  const signal::TimeHistory n = signal::generate_excitation(s);
  const signal::TimeHistory r = rig.play(n);
  sysid::IdentifyOptions id;
  id.kmin = -20;
  id.kmax = 60;
  id.regularizer.kind = sysid::RegularizerKind::Ridge;
  id.gamma = 1e-3;
  const auto ident = sysid::identify_inverse_fir(n, r, id);
  control::NonlinearOptions nl;
  nl.points_per_record = 100;
  nl.max_points = 400;
  control::TrainingSet set(nl);
  set.add_record(ident.model, n, r, true);
  EXPECT_EQ(set.size(), 200);  // D_0 takes half of the bound
  for (int i = 0; i < 5; ++i) {
    set.add_record(ident.model, n, r, false);
    EXPECT_LE(set.size(), 400);
  }
  EXPECT_EQ(set.size(), 400);
  const control::NonlinearPart psi = set.train();
  EXPECT_GT(psi.model.n_support_vectors(), 0);
  EXPECT_EQ(psi.predict(r.data()).rows(), r.samples());
  control::NonlinearOptions too_small;
  too_small.points_per_record = 100;
  too_small.max_points = 150;
  EXPECT_THROW(control::TrainingSet{too_small}, std::invalid_argument);
}

TEST(SvgPlot, EscapesLabelsAndDrawsEverySeries) {
  campaign::PlotSeries a{"a<b", Eigen::VectorXd::LinSpaced(10, 0, 9), Eigen::VectorXd::LinSpaced(10, 1, 10), "", true};
  campaign::PlotSeries b{"b", Eigen::VectorXd::LinSpaced(10, 0, 9), Eigen::VectorXd::Constant(10, 2.0), "#123456", false};
  const std::string svg = campaign::svg_line_plot({a, b}, {.title = "t&t", .x_label = "x", .y_label = "y", .log_y = true});
  EXPECT_NE(svg.find("a&lt;b"), std::string::npos);
  EXPECT_NE(svg.find("t&amp;t"), std::string::npos);
  EXPECT_NE(svg.find("#123456"), std::string::npos);
  std::size_t polylines = 0;
  for (std::size_t p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) ++polylines;
  EXPECT_EQ(polylines, 2u);
}

TEST(Demo, ShortCampaignWritesEveryArtifactAndLinearIterationImproves) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "rigdrive-demo-test";
  std::filesystem::remove_all(dir);
  campaign::DemoOptions opt;
  opt.output_dir = dir;
  opt.noise_s = 40.0;
  opt.target_s = 10.0;
  opt.iterations = 2;
  opt.kmin = -30;
  opt.kmax = 90;
  opt.svr_points = 150;
  std::ostringstream log;
  ASSERT_EQ(campaign::run_demo(opt, log), 0);
  for (const char* f : {"noise.drv", "noise.rsp", "hinv.mat", "desired.rsp", "drive_linear.drv", "response_linear.rsp",
                        "drive_observe-adapt.drv", "drive_observe-adapt-diff.drv", "drive_predict-correct.drv", "drive_frf-linear.drv",
                        "iterations.csv", "report.html", "campaign.toml", "journal.tsv", "hinv_frf.mat"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  }
  const io::Rpc3File desired = io::read_rpc3((dir / "desired.rsp").string());
  EXPECT_EQ(desired.history.samples(), 2048);
  // iterations.csv: the linear strategy's last m is below its first.
  std::ifstream csv(dir / "iterations.csv");
  // Columns by name: m_<channel> per response, then damage_<channel> (the damage ratio at b).
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) header.push_back(line);
  std::size_t last_m = 0, damage_columns = 0;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i].rfind("m_", 0) == 0) last_m = i;
    if (header[i].rfind("damage_", 0) == 0) ++damage_columns;
  }
  ASSERT_GT(last_m, 0u);
  EXPECT_EQ(damage_columns, 2u);
  std::vector<double> linear_m;
  while (std::getline(csv, line)) {
    std::vector<std::string> row;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) row.push_back(line);
    ASSERT_EQ(row.size(), header.size());
    const double damage = std::stod(row.back());
    EXPECT_TRUE(damage > 0.0 && std::isfinite(damage)) << "damage ratio " << row.back();
    if (row[0] == "linear") linear_m.push_back(std::stod(row[last_m]));
  }
  ASSERT_GE(linear_m.size(), 2u);
  EXPECT_LT(linear_m.back(), linear_m.front());
  EXPECT_NE(log.str().find("max m_i per iteration"), std::string::npos);
  std::ifstream html(dir / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("<svg"), std::string::npos);
  EXPECT_NE(page.find("observe-adapt"), std::string::npos);
  EXPECT_NE(page.find("Pseudo-damage ratio per iteration (b = 5)"), std::string::npos);
  EXPECT_NE(page.find("up-crossings per level"), std::string::npos);
  EXPECT_NE(page.find("cycles per range bin"), std::string::npos);
  EXPECT_NE(page.find("Coherence of the noise run"), std::string::npos);
}
