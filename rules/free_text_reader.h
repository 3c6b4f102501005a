#pragma once
// Reading free-text explanations into the rule checker's claims: RoboFail's
// explanations are LLM or annotator sentences ("The robot failed to pick up the pan and instead
// picked up a book.", "The robot never opened the fridge, as a result, it could not retrieve the
// egg.") that no template of text_reader.h matches. This reader looks for a fixed set of clause
// cues in them and reads each cue's phrases with the strict readers of text_reader.h (an
// object name the catalogue knows, a plan-text action, an observation sentence), so a claim is
// made only when its every argument reads; the rest of the text asserts nothing.
//
// The cues, each a proposition of propositions.h:
//   holding(X)          "mis-identified X as Y", "picked up X instead of Y", "instead picked up X",
//                       "X was still inside the robot gripper"
//   dropped(X)          "dropped X", "X was dropped", "X fell"
//   state(X, w)         "X is/was (already) dirty | empty | filled with water | turned on | open
//   ...",
//                       "an empty X", "X that is open"
//   on_top / inside     "X was (placed) on top of Y", "X is inside Y", "there was already an X on
//   Y" failed(A)           "failed to A", "could not A", "was unable to A" before(A, B)        "A
//   before (trying to) B", "B after A", "B after X was turned off" missing_before(D,F) "should have
//   D before F"; "never D", "did not D", "without D-ing",
//                       "forgot to D" with F the pair's failing step (kFailingStep)
// Which cues a text used is its form ("free text: holding, failed"), counted by `cohex rules
// --report` like a template.

#include <string>

#include "rules/text_reader.h"

namespace cohex::rules {

/// The object of the placeholder action that stands for "the step that failed" in a
/// missing_before claim read from free text ("the robot never opened the fridge"): the rule
/// checker replaces it by the attempted action of an observation premise or the last step of a
/// plan premise.
extern const char* const kFailingStep;

/// Whether `a` is the failing-step placeholder.
bool is_failing_step(const Action& a);

/// Reads a free-text explanation; unread (with the reason) when no cue yields a claim.
Reading<ExplanationReading> read_free_text_explanation(const std::string& text);

}  // namespace cohex::rules
