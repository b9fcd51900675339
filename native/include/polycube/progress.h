// Progress and cancelling of the long calls (propose_layout, quad_mesh, hex_mesh).
#pragma once

#include <functional>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace polycube {

// Thrown by a long call whose progress callback asked it to stop; nothing of its result is kept.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};

// A callback(done, total) called from the calling thread between stages (and, where a stage is
// long, inside it). One returning bool cancels the call by returning false (the call throws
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

}  // namespace polycube
