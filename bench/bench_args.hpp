#pragma once
// The key=value arguments of the campaign benchmarks (bench_campaign_strategies,
// bench_composite_iteration): each documents its keys at the top of its source.

#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <string>

namespace rigdrive::bench {

struct Args {
  std::map<std::string, std::string> kv;
  double num(const std::string& k, double fallback) const {
    auto it = kv.find(k);
    return it == kv.end() ? fallback : std::atof(it->second.c_str());
  }
  std::string text(const std::string& k, const std::string& fallback) const {
    auto it = kv.find(k);
    return it == kv.end() ? fallback : it->second;
  }
};

// Every argument as key=value; nullopt (after saying which argument, as `program`) otherwise.
inline std::optional<Args> parse_args(int argc, char** argv, const char* program) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "%s: argument '%s' is not key=value (see the comment at the top of the source)\n", program, a.c_str());
      return std::nullopt;
    }
    args.kv[a.substr(0, eq)] = a.substr(eq + 1);
  }
  return args;
}

}  // namespace rigdrive::bench
