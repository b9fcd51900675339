// Progress and cancelling of the long calls (propose_layout, quad_mesh, hex_mesh).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>

namespace polycube {

// Thrown by a long call whose progress callback asked it to stop; nothing of its result is kept.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

// A callback(done, total) called from the calling thread between stages and, through a
// Heartbeat, inside the long loops of a stage. One returning bool cancels the call by returning false (the call throws
// Cancelled); one returning void only watches, so a call need not poll it between its steps.
class Progress {
 public:
  Progress() = default;
  template <class F, class = std::enable_if_t<std::is_invocable_v<F&, int, int>>>
  Progress(F f) {  // NOLINT: implicit, so that a lambda can be assigned
    if constexpr (std::is_void_v<std::invoke_result_t<F&, int, int>>) {
      fn_ = [f = std::move(f)](int done, int total) mutable {
        f(done, total);
        return true;
      };
    } else {
      fn_ = std::move(f);
      can_cancel_ = true;
    }
  }
  explicit operator bool() const { return bool(fn_); }
  bool can_cancel() const { return can_cancel_; }
  // Reports `done` of `total`; throws Cancelled when the callback returns false.
  void operator()(int done, int total) const {
    if (fn_ && !fn_(done, total)) throw Cancelled();
  }

 private:
  std::function<bool(int, int)> fn_;
  bool can_cancel_ = false;
};

// What a long loop calls between its iterations, from any thread it runs on, so that a cancel
// lands within a fraction of a second: on the thread that made it (the stage's, which takes part
// in its parallel loops), at its first call and then at most every `interval`, it reports where
// its stage stands (`done` of `total`, as the stage last did) through the call's Progress again;
// once that cancelled it throws Cancelled in every thread that calls it. Copies share that state
// (options hold them by value). Default, or from a Progress that cannot cancel: does nothing.
class Heartbeat {
 public:
  Heartbeat() = default;
  Heartbeat(const Progress& progress, int done, int total,
            std::chrono::milliseconds interval = std::chrono::milliseconds(100)) {
    if (progress.can_cancel()) state_ = std::make_shared<State>(progress, done, total, interval);
  }
  void operator()() const {
    if (state_) state_->beat();
  }

 private:
  using Clock = std::chrono::steady_clock;
  struct State {
    State(const Progress& p, int d, int t, std::chrono::milliseconds i)
        : progress(p), done(d), total(t), interval(i) {}
    Progress progress;
    int done, total;
    std::chrono::milliseconds interval;
    std::thread::id owner = std::this_thread::get_id();
    Clock::time_point next;       // the owner's alone
    std::atomic<bool> cancelled{false};

    void beat() {
      if (cancelled.load(std::memory_order_relaxed)) throw Cancelled();
      if (std::this_thread::get_id() != owner) return;  // the callback only on the stage's thread
      const Clock::time_point now = Clock::now();
      if (now < next) return;
      next = now + interval;
      try {
        progress(done, total);
      } catch (const Cancelled&) {
        cancelled = true;
        throw;
      }
    }
  };
  std::shared_ptr<State> state_;
};

}  // namespace polycube
