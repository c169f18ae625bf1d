// Savitzky-Golay smoothing and differentiation of a uniformly sampled signal, as scipy's
// savgol_filter(mode="interp") that nuPlan's state extractors call: a least-squares polynomial of
// order `poly_order` over each window of `window` samples, evaluated (or differentiated) at the
// sample. Near the ends the window is the first/last `window` samples. An even window is placed
// with one more sample before the point than after it. The window shrinks to the signal length.
#pragma once

#include <vector>

namespace up::sim {

std::vector<double> savitzky_golay(const std::vector<double>& signal, int window, int poly_order, int derivative,
                                   double dt);

}  // namespace up::sim
