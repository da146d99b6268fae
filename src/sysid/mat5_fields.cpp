#include "mat5_fields.hpp"

namespace rigdrive::sysid::mat5 {

Variable column(const std::string& name, const Eigen::VectorXd& values) {
  return Variable::array(name, {static_cast<std::int32_t>(values.size()), 1},
                         std::vector<double>(values.data(), values.data() + values.size()));
}

void append_channels(std::vector<Variable>& variables, const std::string& side,
                     const std::vector<signal::ChannelInfo>& channels, Eigen::Index count,
                     const std::string& unnamed_prefix) {
  const bool described = static_cast<Eigen::Index>(channels.size()) == count;
  std::vector<std::string> names, units;
  for (Eigen::Index i = 0; i < count; ++i) {
    if (described) {
      const signal::ChannelInfo& c = channels[static_cast<std::size_t>(i)];
      names.push_back(c.name);
      units.push_back(c.unit);
    } else {
      names.push_back(unnamed_prefix + std::to_string(i + 1));
      units.emplace_back();
    }
  }
  variables.push_back(Variable::text_rows(side + "_names", names));
  variables.push_back(Variable::text_rows(side + "_units", units));
}

}  // namespace rigdrive::sysid::mat5
