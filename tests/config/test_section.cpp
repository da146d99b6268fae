// The one reader of configuration files: each key read once with its check, the keys a section
// did not read refused naming the ones it knows, sub-tables and arrays of tables named by their
// path, every failure one error type naming file, line and key.
#include "config/section.hpp"

#include "rigdrive/config/config_file_error.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

using namespace rigdrive;
using config::Section;

namespace {

enum class Pacing { realtime, lockstep };

// What reading `text` (as "f.toml") with `read` says: "" when it takes it.
std::string error_of(const std::string& text, const std::function<void(Section&)>& read) {
  try {
    Section::read(config::parse_toml_text(text, "f.toml"), read);
  } catch (const config::ConfigFileError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ConfigSection, ReadsEachKeyIntoItsMemberAndLeavesAbsentOnesAtTheirDefault) {
  double rate = 100.0, ramp = 1.0;
  int count = 3;
  std::string name = "none";
  bool flag = false;
  Pacing pacing = Pacing::realtime;
  std::vector<double> weights;
  EXPECT_EQ(error_of("name = \"rig\"\n[p]\nrate = 204.8\ncount = 5\nflag = true\npacing = \"lockstep\"\nweights = [1, 2.5]\n",
                     [&](Section& root) {
                       root.text("name", name);
                       root.table("p", [&](Section& p) {
                         p.positive("rate", rate);
                         p.positive("ramp", ramp);
                         p.integer("count", 1, 10, count);
                         p.boolean("flag", flag);
                         p.choice("pacing", {{"realtime", Pacing::realtime}, {"lockstep", Pacing::lockstep}}, pacing);
                         p.numbers("weights", weights);
                       });
                     }),
            "");
  EXPECT_EQ(name, "rig");
  EXPECT_DOUBLE_EQ(rate, 204.8);
  EXPECT_DOUBLE_EQ(ramp, 1.0);
  EXPECT_EQ(count, 5);
  EXPECT_TRUE(flag);
  EXPECT_EQ(pacing, Pacing::lockstep);
  EXPECT_EQ(weights, (std::vector<double>{1.0, 2.5}));
}

TEST(ConfigSection, AKeyNotReadIsUnknownAndTheKnownOnesAreNamed) {
  double rate = 0, ramp = 0;
  const auto read = [&](Section& root) {
    root.table("playback", [&](Section& p) {
      p.number("rate", rate);
      p.number("ramp", ramp);
    });
  };
  EXPECT_EQ(error_of("[playback]\nrate = 1\nrmap = 2\n", read),
            "f.toml:3: key 'playback.rmap': unknown key (known: ramp, rate)");
  EXPECT_EQ(error_of("[playbak]\nrate = 1\n", read), "f.toml:1: key 'playbak': unknown key (known: playback)");
  // A key made known by refuse() is named among the known ones, and refused when present.
  const auto refusing = [&](Section& root) {
    root.number("rate", rate);
    root.refuse("fmu", "is for kind = \"fmu\"");
  };
  EXPECT_EQ(error_of("rat = 1\n", refusing), "f.toml:1: key 'rat': unknown key (known: fmu, rate)");
  EXPECT_EQ(error_of("fmu = \"a.fmu\"\n", refusing), "f.toml:1: key 'fmu': is for kind = \"fmu\"");
}

TEST(ConfigSection, AnUnknownKeyIsNamedBeforeTheChecksBetweenKeys) {
  // The reader refuses the unread keys before its own checks, so the misspelt key is what it hears of.
  const auto read = [&](Section& root) {
    root.tables("actuator", [&](Section& a, std::size_t) {
      std::string name;
      a.text("name", name);
      a.refuse_unknown();
      if (!a.has("name")) a.fail("name", "every actuator needs a name");
    });
  };
  EXPECT_EQ(error_of("[[actuator]]\nnmae = \"A\"\n", read).rfind("f.toml:2: key 'actuator[0].nmae': unknown key", 0), 0u);
  EXPECT_EQ(error_of("[[actuator]]\nname = \"A\"\n[[actuator]]\nnode = 1\n", read).rfind("f.toml:4: key 'actuator[1].node'", 0), 0u);
  EXPECT_EQ(error_of("[[actuator]]\nname = \"A\"\n[[actuator]]\n", read), "f.toml:3: key 'actuator[1].name': every actuator needs a name");
}

TEST(ConfigSection, NestedArraysOfTablesAreNamedByTheirPath) {
  std::vector<std::string> seen;
  std::function<void(Section&)> entries = [&](Section& s) {
    s.tables("entry", [&](Section& e, std::size_t) {
      seen.push_back(e.path());
      double level = 1;
      e.positive("level", level);
      entries(e);
    });
  };
  EXPECT_EQ(error_of("[[entry]]\n[[entry]]\n[[entry.entry]]\n[[entry.entry]]\nlevel = 0\n", entries),
            "f.toml:5: key 'entry[1].entry[1].level': must be > 0");
  EXPECT_EQ(seen, (std::vector<std::string>{"entry[0]", "entry[1]", "entry[1].entry[0]", "entry[1].entry[1]"}));
  EXPECT_EQ(error_of("entry = 3\n", entries), "f.toml:1: key 'entry': must be an array of tables ([[entry]])");
  EXPECT_EQ(error_of("p = 3\n", [](Section& root) { root.table("p", [](Section&) {}); }),
            "f.toml:1: key 'p': must be a table ([p])");
}

TEST(ConfigSection, EveryCheckNamesTheKeyAndWhatItMustBe) {
  const auto one = [](const std::string& text, const std::function<void(Section&)>& read) {
    return error_of("[s]\n" + text + "\n", [&](Section& root) { root.table("s", read); });
  };
  double x = 0;
  long long n = 0;
  std::string t;
  bool b = false;
  std::vector<std::string> list;
  EXPECT_EQ(one("x = \"a\"", [&](Section& s) { s.number("x", x); }), "f.toml:2: key 's.x': must be a number");
  EXPECT_EQ(one("x = nan", [&](Section& s) { s.finite("x", x); }), "f.toml:2: key 's.x': must be finite");
  EXPECT_EQ(one("x = 0", [&](Section& s) { s.positive("x", x); }), "f.toml:2: key 's.x': must be > 0");
  EXPECT_EQ(one("x = 0", [&](Section& s) { s.positive("x", x, config::Zero::allowed); }), "");
  EXPECT_EQ(one("x = -1", [&](Section& s) { s.positive("x", x, config::Zero::allowed); }), "f.toml:2: key 's.x': must be >= 0");
  EXPECT_EQ(one("x = 1e300", [&](Section& s) { s.positive_at_most("x", 3600.0, x); }),
            "f.toml:2: key 's.x': must be at most 3600");
  EXPECT_EQ(one("n = 2.5", [&](Section& s) { s.integer("n", 1, 9, n); }), "f.toml:2: key 's.n': must be an integer");
  EXPECT_EQ(one("n = 10", [&](Section& s) { s.integer("n", 1, 9, n); }), "f.toml:2: key 's.n': must be 1..9");
  EXPECT_EQ(one("t = 1", [&](Section& s) { s.text("t", t); }), "f.toml:2: key 's.t': must be a string");
  EXPECT_EQ(one("b = 1", [&](Section& s) { s.boolean("b", b); }), "f.toml:2: key 's.b': must be true or false");
  EXPECT_EQ(one("l = [\"a\", 2]", [&](Section& s) { s.texts("l", list); }), "f.toml:2: key 's.l': must be an array of strings");
  EXPECT_EQ(one("t = \"boat\"", [&](Section& s) { s.choice("t", {"trailer", "corners"}, t); }),
            "f.toml:2: key 's.t': must be one of \"trailer\", \"corners\" (not \"boat\")");
  Pacing p = Pacing::realtime;
  EXPECT_EQ(one("p = \"fast\"", [&](Section& s) {
              s.choice("p", {{"realtime", Pacing::realtime}, {"lockstep", Pacing::lockstep}}, p);
            }),
            "f.toml:2: key 's.p': must be one of \"realtime\", \"lockstep\" (not \"fast\")");
}

TEST(ConfigSection, TheLoadNamesAMissingFileAndTheLineOfASyntaxError) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "rigdrive-config-load";
  std::filesystem::create_directories(dir);
  try {
    config::load_toml_file((dir / "none.toml").string());
    FAIL() << "a missing file must be refused";
  } catch (const config::ConfigFileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "none.toml").string() + ": cannot open", 0), 0u) << e.what();
  }
  try {
    config::load_toml_file(dir.string());
    FAIL() << "a directory must be refused";
  } catch (const config::ConfigFileError& e) {
    EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "bad.toml") << "a = 1\n[b\n";
  try {
    config::load_toml_file((dir / "bad.toml").string());
    FAIL() << "a syntax error must be refused";
  } catch (const config::ConfigFileError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "bad.toml").string() + ":2: ", 0), 0u) << e.what();
  }
  std::ofstream(dir / "good.toml") << "a = 1\n";
  EXPECT_EQ(config::load_toml_file((dir / "good.toml").string()).text, "a = 1\n");
}
