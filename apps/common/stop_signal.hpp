// Graceful stop on SIGINT / SIGTERM: while a StopSignal is alive, the first such signal only
// sets a flag that the training loop polls (it then writes a checkpoint and exits); a second
// one terminates at once, as the user expects from pressing Ctrl-C twice.
#pragma once

namespace dg {

class StopSignal {
 public:
  StopSignal();   // installs the handlers
  ~StopSignal();  // restores the previous ones
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  bool requested() const;
  int signal_number() const;  // the signal received, 0 if none
  void reset();               // forget a received signal (tests)
};

}  // namespace dg
