// `rigdrive fmu info` on the FMUs the build makes (tests/fmu/tests.cmake).
#include "run_program.hpp"

#include <gtest/gtest.h>

#include <string>

namespace {

rigdrive::test::ProgramRun fmu_info(const std::string& name) {
  return rigdrive::test::run_program(std::string(RIGDRIVE_BINARY_DIR) + "/bin/rigdrive fmu info " +
                                     std::string(RIGDRIVE_TEST_FMU_DIR) + "/" + name + ".fmu");
}

}  // namespace

TEST(CliFmu, InfoListsTheVariablesACampaignMapsTo) {
  const auto r = fmu_info("trailer");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("co-simulation  yes"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("linux64        binaries/linux64/rigdrive_trailer.so\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("default step   0.0048828125 s (204.8 Hz)"), std::string::npos) << r.output;
  for (const char* line : {"ACT_R                        input                continuous  Real         m          0",
                           "SPINDLE_L_AZ                 output               continuous  Real         m/s^2",
                           "body_mass                    parameter            fixed       Real         kg         600"}) {
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  }
}

TEST(CliFmu, InfoSaysWhatAnFmuLacks) {
  auto r = fmu_info("trailer_no_binary");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("rigdrive_trailer.so is MISSING"), std::string::npos) << r.output;
  r = fmu_info("trailer_model_exchange");
  EXPECT_NE(r.output.find("co-simulation  no (Model Exchange only)"), std::string::npos) << r.output;
}
