#include "world_guard.h"

#include <spdlog/spdlog.h>

namespace sblimp::sim {
namespace {

dds::RunClaim ThisRun() {
  if (auto claim = dds::RunClaim::FromEnvironment()) return *claim;
  return dds::RunClaim::New("sblimp-sim");
}

}  // namespace

WorldGuard::WorldGuard(const dds::Participant& participant, const std::atomic<bool>& stop)
    : claim_(participant, ThisRun()) {
  // Started by a launcher: it looked for rivals before starting anything.
  const bool launched = dds::RunClaim::FromEnvironment().has_value();
  const auto window = launched ? std::chrono::milliseconds(0) : dds::kClaimWindow;
  if (const auto holder = claim_.WaitForWinner(window, &stop))
    throw dds::DomainConflict(dds::DomainTakenMessage(claim_.domain(), *holder));
}

WorldGuard::~WorldGuard() {
  done_.store(true);
  if (watch_.joinable()) watch_.join();
}

void WorldGuard::Watch(std::atomic<bool>* stop) {
  watch_ = std::thread([this, stop] {
    bool warned = false;
    while (!done_.load()) {
      // Running, only an older claim stops this run: a SimStatus writer
      // without one (a stray or hostile participant, or a world of an older
      // build started after this run) must not take every blimp down.
      if (!warned) {
        if (const auto stray = claim_.Winner(true); stray && !stray->claim) {
          spdlog::warn("a SimStatus writer without a run claim joined DDS domain {} ({}): "
                       "ignored while this run flies",
                       claim_.domain(), stray->Describe());
          warned = true;
        }
      }
      if (const auto holder = claim_.Winner(false)) {
        std::lock_guard<std::mutex> lock(mutex_);
        conflict_ = dds::DomainTakenMessage(claim_.domain(), *holder);
        stop->store(true);
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
}

std::string WorldGuard::conflict() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return conflict_;
}

}  // namespace sblimp::sim
