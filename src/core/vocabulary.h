// The one vocabulary of the instruction and plan parsers: colour words, synonym groups folded onto
// canonical words, and the word lists with a role (politeness, list filler, negation, ...).
// The three parsers (core ParseTask, the template planner's grammar, the plan parser) accept
// different paraphrases, so each synonym group is tagged with the readers that fold it: sharing
// one list changes no parser's accepted or refused inputs.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/color.h"

namespace lcagent {

// A parser that reads the vocabulary (bit flags: a synonym group names every reader that folds it).
enum VocabularyReader : unsigned {
  kTaskReader = 1u << 0,         // core ParseTask: the paper's exact task forms, no synonyms
  kInstructionReader = 1u << 1,  // planner/template_planner: paraphrased instructions
  kPlanReader = 1u << 2,         // planner/plan_parser: sub-goal lists as a model writes them
};

// Words one reader folds onto one canonical word ("cube" -> "object").
struct SynonymGroup {
  std::string_view canonical;           // what the words fold to
  unsigned readers;                     // VocabularyReader bits of the parsers that fold them
  std::vector<std::string_view> words;  // lower-case spellings, the canonical one included
};

// Every synonym group; within one reader a word belongs to at most one group.
const std::vector<SynonymGroup>& SynonymGroups();

// The canonical word of a lower-case word for `reader`, or the word itself when no group folds it.
std::string_view FoldWord(std::string_view lower_word, VocabularyReader reader);

// The colour a lower-case word names ("red", "green", "blue"), or nullopt.
std::optional<Color> ColorWord(std::string_view lower_word);

// The noun phrase of an object in task texts and messages: "the red object".
std::string ObjectPhrase(Color c);

// What a word of a fixed list signals to the parser that reads it.
enum class WordRole {
  kPolite,         // instruction: "please", "can you", ...: skipped around the command
  kOtherColour,    // instruction: a colour that is no object of the scene ("yellow")
  kWrongCount,     // instruction: an object count other than three ("two", "4")
  kOtherRelation,  // instruction: a spatial relation other than on top ("under", "beside")
  kListFiller,     // plan list: words with no content ("and", "then", "first", "step")
  kNegation,       // plan list: words that negate a sub-goal ("not", "never")
};

// True when a lower-case word is in the list of `role`.
bool HasWordRole(std::string_view lower_word, WordRole role);

}  // namespace lcagent
