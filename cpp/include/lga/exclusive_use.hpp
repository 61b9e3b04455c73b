// One caller at a time for a stateful object shared between threads (docs/design/robustness.md §1).
//
// The stateful classes (R6BReader, ReachingExperiment, RewardStatistics, the online learners) are not
// safe to use from two threads at once: they reuse buffers and grow vectors in place. Each holds an
// ExclusiveUse flag. A call that works without the Python GIL enters it (under the GIL) for its whole
// duration; a call that runs under the GIL only checks it. A second caller meanwhile gets
// std::runtime_error (Python RuntimeError) naming the object and the call, instead of corrupting it.
// Copies of an object get a fresh, idle flag.
#pragma once

#include <atomic>
#include <stdexcept>
#include <string>

namespace lga {

class ExclusiveUse {
 public:
  ExclusiveUse() = default;
  ExclusiveUse(const ExclusiveUse&) noexcept {}
  ExclusiveUse& operator=(const ExclusiveUse&) noexcept { return *this; }

  // Marks the object busy until the Scope ends; throws if it is busy already.
  class Scope {
   public:
    explicit Scope(const ExclusiveUse& u, const char* what) : flag_(&u.busy_) {
      bool idle = false;
      if (!flag_->compare_exchange_strong(idle, true)) {
        flag_ = nullptr;
        throw std::runtime_error(busy_message(what));
      }
    }
    ~Scope() {
      if (flag_) flag_->store(false);
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    std::atomic<bool>* flag_;
  };

  // Throws unless the object is idle (for calls that do their work while no one else can enter).
  void check_idle(const char* what) const {
    if (busy_.load()) throw std::runtime_error(busy_message(what));
  }
  bool busy() const noexcept { return busy_.load(); }

 private:
  static std::string busy_message(const char* what) {
    return std::string(what) +
           ": the object is in use by another thread (one caller at a time: give each thread its own object, or "
           "serialise the calls with a lock)";
  }
  mutable std::atomic<bool> busy_{false};
};

}  // namespace lga
