// Elapsed times: measuring a stage in milliseconds, and printing a duration for progress lines.
#pragma once

#include <chrono>
#include <string>

namespace partasm::pipeline {

/// Milliseconds from t0 to now on the steady clock.
double ms_since(std::chrono::steady_clock::time_point t0);

/// "1m05s", "2h03m", "12s"; "?" for a negative, non-finite or absurd (> 1e8 s) duration.
std::string format_duration(double seconds);

}  // namespace partasm::pipeline
