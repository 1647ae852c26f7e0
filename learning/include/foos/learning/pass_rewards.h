// The rewards of the forward pass's state machine (forward_pass.h), one per state a transition
// enters; the timeout, a truncation, pays 0. Defaults: the files' values (docs/results.md,
// Fig. 8); a training file may set any of them (foos.pass_rewards), for reward-design studies.
#pragma once

namespace foos::learning {

struct PassRewards {
  // The paper gives none for its Fig. 5. The pass, the ball reaching the receiver and the catch
  // pay in increasing amounts (together +5), a block or a lost ball -1, and a missed catch -2:
  // it takes the reception's +1 back, so that a pass the receiver cannot hold nets 0, no more
  // than a timeout (with -1 it netted +1, a sure reward that kept the agents on hard passes:
  // lesson 0 alone, 4 M steps, greedy success 0.41 with -1 and gamma 0.99, 0.60 with -2 and
  // gamma 0.995). It also means that a pass past the opponent that is then missed nets what a
  // blocked one does.
  double passed = 1.0;
  double received = 1.0;
  double caught = 3.0;
  double blocked = -1.0;
  double lost = -1.0;
  double missed_catch = -2.0;

  bool operator==(const PassRewards&) const = default;
};

}  // namespace foos::learning
