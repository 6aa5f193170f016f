// Arbiters: subsumption, weighted fusion, winner-take-all, DAMN-style voting and the state
// machine. Every arbiter's inputs are behaviours or nested arbiters (see BuildContext::input);
// an input counts as active when its activation exceeds its threshold (default 0). With no
// active input an arbiter proposes nothing (activation 0, command 0).
#pragma once

#include <vector>

#include "vehicles/core/registry.h"

namespace vehicles::arbiters {

// One candidate command of the voting arbiter: forward speed and turn as fractions of the
// max wheel speed; the command is left = speed - turn, right = speed + turn (clamped).
struct Candidate {
  double speed = 0.0;
  double turn = 0.0;  // > 0 turns left (counter-clockwise)
};

// DAMN-style vote of a proposal for a candidate: exp(-d^2 / (2 spread^2)), d the distance in
// (speed, turn) space between the candidate and the proposal's own (speed, turn).
double vote(const Proposal& proposal, const Candidate& candidate, double spread);

// The squared distance d^2 in (speed, turn) space between a proposal and a candidate.
double distance2(const Proposal& proposal, const Candidate& candidate);

// Registers subsumption, weighted, winner_take_all, voting and state_machine.
void registerArbiters(Registry& registry);

// Declares the state machine's parameters again from the current action kinds (actionKinds()),
// once a plug-in has added some, so that its transitions and rules accept them.
void redeclareStateMachine(Registry& registry);

}  // namespace vehicles::arbiters
