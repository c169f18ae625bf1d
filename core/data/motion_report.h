// Renders motion statistics as text a person can read or open: a Markdown report, CSV tables and
// SVG charts (grouped bars of the history distribution per dataset; one transition heat map per
// dataset). Pure functions returning strings; launch/command_analyze.cpp writes the files.
#pragma once

#include "core/data/motion_statistics.h"

#include <span>
#include <string>

namespace up {

inline constexpr int kTopTransitions = 7;  // the paper: seven dominant transitions cover > 80 %

std::string motion_report_markdown(std::span<const MotionStatistics> datasets, const MotionThresholds& thresholds);
std::string motion_distribution_csv(std::span<const MotionStatistics> datasets);  // dataset,part,type,count,share
std::string motion_transitions_csv(std::span<const MotionStatistics> datasets);   // dataset,from,to,count,share,rank
std::string motion_distribution_svg(std::span<const MotionStatistics> datasets);
std::string motion_transition_heatmap_svg(const MotionStatistics& dataset);

}  // namespace up
