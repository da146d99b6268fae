// The FMI 2.0 importer against real FMUs that the build makes (tests.cmake): the trailer and
// corners plants of rigdrive-sim behind the FMI entry points must answer a drive as the offline
// plant does, and the bad FMUs must be refused with errors that say what is wrong.

#include "rigdrive/fmu/cosim_player.hpp"
#include "rigdrive/fmu/fmu.hpp"
#include "rigdrive/fmu/model_description.hpp"
#include "rigdrive/sim/corners.hpp"
#include "rigdrive/sim/trailer.hpp"

#include "run_program.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using rigdrive::fmu::CosimPlayer;
using rigdrive::fmu::FmuError;
using rigdrive::fmu::PlayerSetup;
using rigdrive::signal::TimeHistory;

namespace {

fs::path test_fmu(const std::string& name) { return fs::path(RIGDRIVE_TEST_FMU_DIR) / (name + ".fmu"); }

// A drive that moves the plants well into their nonlinear range (servo velocity limit, stops):
// two sines per channel with a step, different per channel so that a swapped mapping shows.
TimeHistory test_drive(int channels, double rate, Eigen::Index samples,
                       const std::vector<rigdrive::signal::ChannelInfo>& names) {
  TimeHistory d(names, rate, samples);
  for (Eigen::Index t = 0; t < samples; ++t) {
    const double s = static_cast<double>(t) / rate;
    for (int c = 0; c < channels; ++c) {
      d(t, c) = 0.02 * std::sin(2 * M_PI * (1.3 + 0.7 * c) * s) + 0.008 * std::sin(2 * M_PI * (11.0 + 3.1 * c) * s + c) +
                (t > 300 + 40 * c ? 0.03 : 0.0);
    }
  }
  return d;
}

std::vector<rigdrive::signal::ChannelInfo> generated_names(int n) {
  std::vector<rigdrive::signal::ChannelInfo> v;
  for (int c = 0; c < n; ++c) v.push_back({"DRIVE" + std::to_string(c + 1), "m"});
  return v;
}

double max_abs_difference(const TimeHistory& a, const TimeHistory& b) {
  EXPECT_EQ(a.samples(), b.samples());
  EXPECT_EQ(a.channels(), b.channels());
  return (a.data() - b.data()).cwiseAbs().maxCoeff();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FmuError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ModelDescription, ReadsVariablesUnitsAndTheCoSimulationInterface) {
  const auto md = rigdrive::fmu::read_model_description(test_fmu("trailer"));
  EXPECT_EQ(md.fmi_version, "2.0");
  ASSERT_TRUE(md.co_simulation.has_value());
  EXPECT_EQ(md.co_simulation->model_identifier, "rigdrive_trailer");
  ASSERT_TRUE(md.default_step.has_value());
  EXPECT_EQ(*md.default_step, 1.0 / 204.8);
  const auto* out = md.find("SPINDLE_R_AZ");
  ASSERT_NE(out, nullptr);
  EXPECT_EQ(out->value_reference, 101u);
  EXPECT_EQ(out->causality, rigdrive::fmu::Causality::output);
  EXPECT_EQ(out->unit, "m/s^2");  // through its declaredType
  const auto* mass = md.find("body_mass");
  ASSERT_NE(mass, nullptr);
  EXPECT_EQ(mass->variability, rigdrive::fmu::Variability::fixed);
  EXPECT_EQ(mass->start, 600.0);
}

TEST(ModelDescription, AgreesWithPythonsZipAndXmlReaders) {
  for (const char* name : {"trailer", "corners", "trailer_mistyped"}) {
    const auto py = rigdrive::test::run_program(std::string(RIGDRIVE_SYSTEM_PYTHON) + " " + RIGDRIVE_TEST_SCRIPTS_DIR +
                                                "/list_variables.py " + test_fmu(name).string());
    ASSERT_EQ(py.status, 0) << py.output;
    std::ostringstream ours;
    for (const auto& v : rigdrive::fmu::read_model_description(test_fmu(name)).variables) {
      char start[40] = "";
      if (v.start) std::snprintf(start, sizeof start, "%.17g", *v.start);
      ours << v.name << '\t' << v.value_reference << '\t' << to_string(v.causality) << '\t' << to_string(v.variability)
           << '\t' << to_string(v.type) << '\t' << start << '\n';
    }
    EXPECT_EQ(ours.str(), py.output) << name;
  }
}

TEST(ModelDescription, BadTextSaysWhereAndWhat) {
  using rigdrive::fmu::parse_model_description;
  const auto error = [](const std::string& xml) {
    try {
      parse_model_description(xml, "md.xml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\">\n<ModelVariables>").find("md.xml:2: not well-formed"),
            std::string::npos);
  EXPECT_NE(error("<fmiModelDescription fmiVersion=\"1.0\" guid=\"g\"/>").find("rigdrive imports FMI 2.0"), std::string::npos);
  EXPECT_NE(error("<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\"><ModelVariables>\n"
                  "<ScalarVariable name=\"x\"><Real/></ScalarVariable></ModelVariables></fmiModelDescription>")
                .find("md.xml:2: ScalarVariable \"x\" has no valueReference"),
            std::string::npos);
  EXPECT_NE(error("<fmiModelDescription fmiVersion=\"2.0\" guid=\"g\"><ModelVariables>"
                  "<ScalarVariable name=\"x\" valueReference=\"1\"/></ModelVariables></fmiModelDescription>")
                .find("declares no type"),
            std::string::npos);
}

TEST(CosimPlayer, TrailerFmuAnswersAsTheOfflinePlant) {
  CosimPlayer player(test_fmu("trailer"), {});
  EXPECT_EQ(player.sample_rate(), 204.8);  // from the DefaultExperiment
  ASSERT_EQ(player.drive_channels(), 2);
  ASSERT_EQ(player.response_channels(), 2);
  EXPECT_EQ(player.output_channels()[1].name, "SPINDLE_R_AZ");
  EXPECT_EQ(player.output_channels()[1].unit, "m/s^2");
  const TimeHistory drive = test_drive(2, 204.8, 1200, generated_names(2));
  rigdrive::sim::TrailerAxle plant(rigdrive::sim::TrailerParams{});
  const TimeHistory expected = rigdrive::sim::simulate(plant, drive);
  ASSERT_GT(expected.data().cwiseAbs().maxCoeff(), 1.0);  // the drive does move the axle
  EXPECT_LE(max_abs_difference(player.play(drive), expected), 1e-12);
  // A second play starts from rest again (fmi2Reset).
  EXPECT_LE(max_abs_difference(player.play(drive), expected), 1e-12);
}

TEST(CosimPlayer, ResponseOfTickTIsSampledBeforeCommandTApplies) {
  CosimPlayer player(test_fmu("trailer"), {});
  TimeHistory drive(generated_names(2), 204.8, 200);
  for (Eigen::Index t = 100; t < 200; ++t) drive(t, 0) = 0.01;
  const TimeHistory r = player.play(drive);
  // Nothing has moved up to and including tick 100, the tick whose command is the step.
  EXPECT_LE(r.data().topRows(101).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(std::abs(r(101, 0)), 1e-6);
}

TEST(CosimPlayer, DriveChannelsNamedAfterInputsAreMappedByName) {
  CosimPlayer player(test_fmu("trailer"), {});
  const TimeHistory positional = test_drive(2, 204.8, 600, {{"ACT_L", "m"}, {"ACT_R", "m"}});
  const TimeHistory swapped = positional.select_channels({1, 0});  // columns ACT_R, ACT_L
  EXPECT_EQ(swapped.info(0).name, "ACT_R");
  EXPECT_LE(max_abs_difference(player.play(swapped), player.play(positional)), 0.0);
  TimeHistory mixed = positional;
  mixed.info(1).name = "DRIVE2";
  EXPECT_NE(error_of([&] { player.play(mixed); }).find("drive channel \"DRIVE2\" is not one of the FMU rig's inputs"),
            std::string::npos);
}

TEST(CosimPlayer, CornersFmuAnswersAsTheOfflinePlant) {
  CosimPlayer player(test_fmu("corners"), {});
  ASSERT_EQ(player.drive_channels(), 4);
  ASSERT_EQ(player.response_channels(), 8);
  const TimeHistory drive = test_drive(4, 204.8, 800, generated_names(4));
  rigdrive::sim::CornersVehicle plant(rigdrive::sim::CornersParams{});
  EXPECT_LE(max_abs_difference(player.play(drive), rigdrive::sim::simulate(plant, drive)), 1e-12);
}

TEST(CosimPlayer, ParametersAndCommunicationStepsPerTick) {
  // Two communication steps per tick, the command held over both: the FMU's plant at twice the
  // rate with half the substeps integrates on the same grid as the offline plant.
  PlayerSetup setup;
  setup.sample_rate_hz = 204.8;
  setup.steps_per_tick = 2;
  setup.parameters = {{"sample_rate_hz", 409.6}, {"substeps", 5}, {"body_mass", 700}};
  CosimPlayer player(test_fmu("trailer"), setup);
  const TimeHistory drive = test_drive(2, 204.8, 1000, generated_names(2));
  rigdrive::sim::TrailerParams heavy;
  heavy.body_mass = 700;
  rigdrive::sim::TrailerAxle plant(heavy);
  const TimeHistory expected = rigdrive::sim::simulate(plant, drive);
  EXPECT_LE(max_abs_difference(player.play(drive), expected), 1e-12);
  rigdrive::sim::TrailerAxle standard(rigdrive::sim::TrailerParams{});
  EXPECT_GT(max_abs_difference(rigdrive::sim::simulate(standard, drive), expected), 1e-3);  // the mass mattered
  // Without the parameters the FMU refuses a step of half its period, and says so.
  PlayerSetup plain;
  plain.sample_rate_hz = 204.8;
  plain.steps_per_tick = 2;
  CosimPlayer refusing(test_fmu("trailer"), plain);
  const std::string e = error_of([&] { refusing.play(drive); });
  EXPECT_NE(e.find("fmi2DoStep at t = 0.000000 s returned fmi2Error"), std::string::npos) << e;
  EXPECT_NE(e.find("is not 1 / sample_rate_hz"), std::string::npos) << e;
}

TEST(CosimPlayer, BadFmusAreRefusedWithTheirReason) {
  const auto opened = [](const std::string& name, PlayerSetup setup = {}) {
    return error_of([&] { CosimPlayer p(test_fmu(name), std::move(setup)); });
  };
  EXPECT_NE(opened("trailer_model_exchange").find("no co-simulation interface (Model Exchange only)"), std::string::npos);
  EXPECT_NE(opened("trailer_no_binary").find("no linux64 binary binaries/linux64/rigdrive_trailer.so in the FMU (it carries no binaries at all)"),
            std::string::npos);
  PlayerSetup named;
  named.inputs = {"ACT_L", "ACT_R"};
  EXPECT_NE(opened("trailer_mistyped", named).find("variable \"ACT_R\" (wanted as input) is Integer, rigdrive exchanges Real"),
            std::string::npos);
  EXPECT_NE(opened("trailer_misnamed", named).find("no variable \"ACT_R\" (wanted as input); its Real inputs are: ACT_L, ACT_RIGHT"),
            std::string::npos);
  PlayerSetup output_as_input;
  output_as_input.inputs = {"ACT_L", "SPINDLE_L_AZ"};
  EXPECT_NE(opened("trailer", output_as_input).find("\"SPINDLE_L_AZ\" (wanted as input) has causality output"), std::string::npos);
  PlayerSetup bad_parameter;
  bad_parameter.parameters = {{"tire_mass", 3.0}};
  EXPECT_NE(opened("trailer", bad_parameter).find("no variable \"tire_mass\" (wanted as parameter)"), std::string::npos);
  EXPECT_NE(opened("does_not_exist").find("no such FMU file"), std::string::npos);
  const fs::path text = fs::path(::testing::TempDir()) / "not_a_zip.fmu";
  std::ofstream(text) << "<fmiModelDescription/>";
  EXPECT_NE(error_of([&] { CosimPlayer p(text, {}); }).find("not an FMU (an FMU is a zip archive)"), std::string::npos);
}

TEST(CosimPlayer, AFailedStepCarriesTheFmusLogAndAResetFailureIsNamed) {
  const TimeHistory drive = test_drive(2, 204.8, 300, generated_names(2));
  CosimPlayer failing(test_fmu("trailer_failing"), {});
  const std::string e = error_of([&] { failing.play(drive); });
  EXPECT_NE(e.find("fmi2DoStep at t = 0.488281 s returned fmi2Error; the FMU logged:"), std::string::npos) << e;
  EXPECT_NE(e.find("solver failure at t = 0.488281 s"), std::string::npos) << e;
  // The failed instance is freed; a drive short of the failing step plays on a new one, from rest.
  const TimeHistory short_drive = drive.segment(0, 90);
  rigdrive::sim::TrailerAxle plant(rigdrive::sim::TrailerParams{});
  EXPECT_LE(max_abs_difference(failing.play(short_drive), rigdrive::sim::simulate(plant, short_drive)), 1e-12);

  CosimPlayer no_reset(test_fmu("trailer_no_reset"), {});
  EXPECT_NO_THROW(no_reset.play(drive));
  const std::string r = error_of([&] { no_reset.play(drive); });
  EXPECT_NE(r.find("fmi2Reset (the FMU cannot reset"), std::string::npos) << r;
  EXPECT_NE(r.find("fmi2Reset is not supported by this model"), std::string::npos) << r;
}

TEST(CosimPlayer, ADriveAtAnotherRateIsRefused) {
  CosimPlayer player(test_fmu("trailer"), {});
  const TimeHistory drive = test_drive(2, 200.0, 100, generated_names(2));
  EXPECT_NE(error_of([&] { player.play(drive); }).find("the drive is at 200 Hz, the FMU rig runs at 204.8 Hz"), std::string::npos);
}
