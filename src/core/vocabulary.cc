#include "core/vocabulary.h"

#include <algorithm>

namespace lcagent {
namespace {

constexpr unsigned kInstructionAndPlan = kInstructionReader | kPlanReader;

// One fixed word list and its role.
struct RoleList {
  WordRole role;
  std::vector<std::string_view> words;
};

const std::vector<RoleList>& RoleLists() {
  static const std::vector<RoleList> lists = {
      {WordRole::kPolite, {"please", "can", "could", "would", "will", "you", "kindly", "robot", "now", ","}},
      {WordRole::kOtherColour,
       {"yellow", "purple", "orange", "black", "white", "pink", "brown", "grey", "gray", "cyan", "magenta",
        "violet", "gold", "silver"}},
      {WordRole::kWrongCount, {"two", "four", "five", "2", "4", "5"}},
      {WordRole::kOtherRelation, {"under", "below", "beneath", "beside", "next", "near", "behind"}},
      {WordRole::kListFiller,
       {"and", "then", "first", "firstly", "second", "secondly", "third", "thirdly", "fourth", "next",
        "finally", "lastly", "after", "afterwards", "that", "step", "steps", "subgoal", "subgoals",
        "sub-goal", "sub-goals", "goal", "goals", "the", "ii", "iii", "iv"}},
      {WordRole::kNegation, {"not", "no", "never", "without", "cannot", "avoid", "except", "unless", "nor"}},
  };
  return lists;
}

bool Contains(const std::vector<std::string_view>& words, std::string_view w) {
  return std::find(words.begin(), words.end(), w) != words.end();
}

}  // namespace

const std::vector<SynonymGroup>& SynonymGroups() {
  // Instructions tell apart one object and all of them ("all three objects"); lists do not, and
  // lists also read the inflected verbs and copulas of sentences that describe a state.
  static const std::vector<SynonymGroup> groups = {
      {"object", kInstructionAndPlan, {"object", "block", "cube", "box", "brick", "one", "piece"}},
      {"object", kPlanReader, {"objects", "blocks", "cubes", "boxes", "item"}},
      {"objects", kInstructionReader, {"objects", "blocks", "cubes", "boxes", "bricks", "ones", "pieces"}},
      {"stack", kInstructionAndPlan, {"stack", "put", "place", "set", "move", "lay"}},
      {"stack", kInstructionReader, {"position"}},
      {"stack", kPlanReader,
       {"stacks", "stacked", "stacking", "places", "placed", "placing", "puts", "putting", "moved", "laid",
        "sitting", "sits", "resting", "rests", "lying", "lies", "standing", "stands", "positioned", "located"}},
      {"grasp", kInstructionAndPlan, {"grasp", "grab", "grip", "hold", "lift", "pick"}},
      {"grasp", kInstructionReader, {"take", "seize"}},
      {"grasp", kPlanReader,
       {"grasping", "grasps", "grasped", "holding", "holds", "held", "grabbing", "grabs", "grabbed", "gripping",
        "grips", "gripped", "picking", "picks", "picked", "lifting", "lifts", "lifted"}},
      {"on", kInstructionAndPlan, {"on", "onto", "atop", "upon"}},
      {"the", kInstructionAndPlan, {"the", "a", "an"}},
      {"build", kInstructionReader, {"build", "make", "form", "create"}},
      {"robot", kPlanReader, {"robot", "robots", "robot's", "arm", "gripper"}},
      {"is", kPlanReader, {"is", "was", "has", "are", "be", "been", "now", "currently", "will", "should"}},
  };
  return groups;
}

std::string_view FoldWord(std::string_view lower_word, VocabularyReader reader) {
  for (const SynonymGroup& g : SynonymGroups()) {
    if ((g.readers & reader) && Contains(g.words, lower_word)) return g.canonical;
  }
  return lower_word;
}

std::optional<Color> ColorWord(std::string_view lower_word) {
  for (Color c : kAllColors) {
    if (lower_word == ColorName(c)) return c;
  }
  return std::nullopt;
}

std::string ObjectPhrase(Color c) { return "the " + std::string(ColorName(c)) + " object"; }

bool HasWordRole(std::string_view lower_word, WordRole role) {
  for (const RoleList& l : RoleLists()) {
    if (l.role == role && Contains(l.words, lower_word)) return true;
  }
  return false;
}

}  // namespace lcagent
