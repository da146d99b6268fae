#pragma once
// The rig a strategy's own short plays go to (stretch-newton's, control/stretch_newton.hpp): the
// campaign's journaled rig, so that a short play is kept like any play and a resumed campaign
// answers it from the journal; each labelled after the full play it is made for
// ("stretch-newton-3.short-12"), so that journal.tsv and plays/ say what it was; and checked
// against the actuators' limits first, as a full play is (refused: control::DriveRefused, nothing
// played). The full play keeps its own label.

#include "rigdrive/campaign/play_journal.hpp"
#include "rigdrive/control/iteration.hpp"

#include <functional>
#include <optional>
#include <string>

namespace rigdrive::campaign {

class ShortPlayRig final : public control::Rig {
 public:
  using Check = std::function<std::optional<std::string>(const signal::TimeHistory&)>;
  ShortPlayRig(JournaledRig& rig, Check check) : rig_(rig), check_(std::move(check)) {}

  signal::TimeHistory play(const signal::TimeHistory& drive) override {
    const std::string full = rig_.next_label();
    if (check_) {
      if (auto why = check_(drive)) throw control::DriveRefused("short play: " + *why);
    }
    if (full != for_) {
      for_ = full;
      made_ = 0;
    }
    rig_.label_next(full + ".short-" + std::to_string(++made_));
    struct Restore {
      JournaledRig& rig;
      const std::string& label;
      ~Restore() { rig.label_next(label); }
    } restore{rig_, full};
    return rig_.play(drive);
  }
  Eigen::Index drive_channels() const override { return rig_.drive_channels(); }
  Eigen::Index response_channels() const override { return rig_.response_channels(); }
  double sample_rate() const override { return rig_.sample_rate(); }
  std::string describe() const override { return rig_.describe(); }

 private:
  JournaledRig& rig_;
  Check check_;
  std::string for_;  // the full play's label the count is for
  int made_ = 0;
};

}  // namespace rigdrive::campaign
