#pragma once
// A strategy that hands every call to another one: the benchmark's probes derive from it and
// override only the call they change (a different first drive, a weighted or held proposal).

#include "rigdrive/control/iteration.hpp"

#include <memory>
#include <string>
#include <utility>

namespace rigdrive::bench {

class WrappedStrategy : public control::Strategy {
 public:
  explicit WrappedStrategy(std::shared_ptr<control::Strategy> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  signal::TimeHistory first_drive(const signal::TimeHistory& desired) override { return inner_->first_drive(desired); }
  void observe(const signal::TimeHistory& drive, const signal::TimeHistory& response) override { inner_->observe(drive, response); }
  signal::TimeHistory propose(const signal::TimeHistory& desired, const signal::TimeHistory& best_drive,
                              const signal::TimeHistory& best_response) override {
    return inner_->propose(desired, best_drive, best_response);
  }

 private:
  std::shared_ptr<control::Strategy> inner_;
};

}  // namespace rigdrive::bench
