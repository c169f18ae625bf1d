// The Table 1 report of a dictionary: counts agree with classifying every pair directly.
#include "core/dictionary/dictionary_table.h"

#include "core/world/unicycle_pairs.h"

#include <gtest/gtest.h>

namespace up {
namespace {

TEST(DictionaryTable, CountsAgreeWithClassifyingEveryPair) {
  const std::vector<TrajectoryPair> pairs = generate_synthetic_pairs({2000, 41});
  const TrajectoryDictionary d = build_trajectory_dictionary(pairs, {});
  std::array<std::array<int64_t, kMotionTypes>, kPairSources> inputs{};
  for (const TrajectoryPair& p : pairs)
    ++inputs[static_cast<int>(p.source)][static_cast<int>(classify_motion(p.history, kHistoryFeatures, kStepSeconds))];
  for (int source = 0; source < kPairSources; ++source) EXPECT_EQ(d.input_motion[source].history, inputs[source]);
  EXPECT_EQ(d.input_motion[static_cast<int>(PairSource::kWaymo)].pairs +
                d.input_motion[static_cast<int>(PairSource::kLyft)].pairs,
            2000);

  std::array<int64_t, kMotionTypes> entries{};
  for (int64_t i = 0; i < d.size(); ++i) {
    const std::span<const float> history(d.histories.data() + i * 100, 100);
    ++entries[static_cast<int>(classify_motion(history, kHistoryFeatures, kStepSeconds))];
  }
  EXPECT_EQ(d.entry_motion.history, entries);
  EXPECT_EQ(d.entry_motion.pairs, d.size());

  const std::string csv = dictionary_table_csv(d);
  EXPECT_EQ(csv.rfind("dataset,part,stationary,forward,left_turn,right_turn,total,turn_share\n", 0), 0u);
  const std::string dictionary_row = "dictionary,history," + std::to_string(entries[0]) + "," +
                                     std::to_string(entries[1]) + "," + std::to_string(entries[2]) + "," +
                                     std::to_string(entries[3]) + "," + std::to_string(d.size()) + ",";
  EXPECT_NE(csv.find(dictionary_row), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 3);  // waymo, lyft, dictionary; history and future
  const std::string markdown = dictionary_table_markdown(d);
  EXPECT_NE(markdown.find("| waymo |"), std::string::npos);
  EXPECT_NE(markdown.find("| dictionary |"), std::string::npos);
  EXPECT_NE(markdown.find("0.35 rad"), std::string::npos);
}

}  // namespace
}  // namespace up
