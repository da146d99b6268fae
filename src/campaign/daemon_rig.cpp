#include "rigdrive/campaign/daemon_rig.hpp"

#include "rigdrive/control/iteration.hpp"
#include "rigdrive/io/rpc3.hpp"
#include "rigdrive/link/control_client.hpp"
#include "rigdrive/link/control_protocol.hpp"
#include "rigdrive/link/limits_reply.hpp"

#include <sstream>

namespace rigdrive::campaign {

DaemonRig::DaemonRig(std::string socket_path) : socket_(std::move(socket_path)) {
  link::ControlClient client(socket_);
  status_ = client.request("status");
  const std::string rate = link::field_value(status_, "rate_hz");
  const std::string actuators = link::field_value(status_, "actuators");
  const std::string responses = link::field_value(status_, "responses");
  if (rate.empty() || actuators.empty() || responses.empty()) {
    throw std::runtime_error("rigdrived at " + socket_ + " did not say its rate and channels (status: '" + status_ +
                             "'): is it an older rigdrived?");
  }
  sample_rate_ = std::stod(rate);
  drive_channels_ = std::stol(actuators);
  response_channels_ = std::stol(responses);
}

std::optional<rig::RigConfig> DaemonRig::limits() const {
  link::ControlClient client(socket_);
  const std::string reply = client.request("limits");
  if (reply.rfind("refused unknown command", 0) == 0) return std::nullopt;
  return link::parse_limits_reply(reply);
}

std::string DaemonRig::describe() const {
  return "rigdrived at " + socket_ + " (" + std::to_string(drive_channels_) + " actuators, " +
         std::to_string(response_channels_) + " responses, " + link::field_value(status_, "rate_hz") + " Hz, " +
         link::field_value(status_, "interface") + ")";
}

signal::TimeHistory DaemonRig::play(const signal::TimeHistory& drive) {
  io::Rpc3WriteOptions o;
  o.floating_point = true;
  o.time_type = io::Rpc3TimeType::Drive;
  o.date = "";
  const std::vector<std::uint8_t> bytes = io::encode_rpc3(drive, o);
  link::ControlClient client(socket_);
  const auto result = client.play(bytes, [&](long long i, long long n, const std::string&) {
    if (on_progress) on_progress(i, n);
  });
  if (result.refused) throw control::DriveRefused("rigdrived refused the drive: " + result.reply);
  std::istringstream words(result.reply);
  std::string done, state;
  words >> done >> state;
  if (done != "done" || state != "ok") {
    throw std::runtime_error("the rig did not complete the drive (" + result.reply + "): the response is not used");
  }
  signal::TimeHistory response = io::read_rpc3_from_memory(result.file, "the recorded response").history;
  if (response.samples() != drive.samples()) {
    throw std::runtime_error("rigdrived returned " + std::to_string(response.samples()) + " response samples for a drive of " +
                             std::to_string(drive.samples()));
  }
  if (response.channels() < response_channels_) {
    throw std::runtime_error("rigdrived returned " + std::to_string(response.channels()) + " channels, expected at least " +
                             std::to_string(response_channels_) + " responses");
  }
  // The play window holds the responses first, then the commands and feedback (daemon/recorder.hpp).
  std::vector<signal::ChannelInfo> info(response.channel_infos().begin(),
                                        response.channel_infos().begin() + response_channels_);
  return signal::TimeHistory(std::move(info), drive.sample_rate(), response.data().leftCols(response_channels_));
}

}  // namespace rigdrive::campaign
