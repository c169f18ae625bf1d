// The paper's Table 1 for a built dictionary: motion types (Stationary, Forward, Left Turn, Right
// Turn, Total) of the input pairs per source dataset and of the dictionary's entries, and the
// entries' share of turns. Rows count pairs by the motion type of their history (the part the
// dictionary bins and retrieves by); a second table counts them by their future. Thresholds are
// reported with the tables. Pure functions returning text; launch/ writes the files.
#pragma once

#include "core/dictionary/trajectory_dictionary.h"

#include <string>

namespace up {

std::string dictionary_table_markdown(const TrajectoryDictionary& dictionary);
// dataset,part,stationary,forward,left_turn,right_turn,total,turn_share  (part: history | future)
std::string dictionary_table_csv(const TrajectoryDictionary& dictionary);

}  // namespace up
