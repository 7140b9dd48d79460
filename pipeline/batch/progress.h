// Progress of a long job on stderr: a bar redrawn in place on a terminal, or a plain log line
// every interval otherwise. Used by the batch driver (preprocess, assemble --out-dir) and eval.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <string>
#include <thread>

namespace partasm::pipeline {

enum class ProgressMode {
    automatic,  ///< a redrawn bar on a TTY (stderr), a plain line every interval otherwise
    bar,        ///< always the bar
    lines,      ///< always plain lines
    none,
};

/// "auto" / "bar" / "lines" / "none"; throws Error(usage) otherwise.
ProgressMode parse_progress_mode(const std::string& text);

struct ProgressOptions {
    ProgressMode mode = ProgressMode::automatic;
    /// Seconds between plain progress lines (ProgressMode::lines). Default 10.
    double interval_s = 10.0;
    /// What the items are called ("shapes").
    std::string unit = "items";
    /// Put in front of every line ("[rank 1/4] ", "eval: "), may be empty.
    std::string prefix;
};

/// Shows `done` (and `failed`, when given) out of `total` from its own thread until stopped or
/// destroyed; the counters are read, never written. Nothing is shown for ProgressMode::none or
/// a total of 0. A stopped bar is drawn once more, as it ends, and ended with a newline.
class ProgressDisplay {
public:
    ProgressDisplay(std::size_t total, ProgressOptions options,
                    const std::atomic<std::size_t>& done,
                    const std::atomic<std::size_t>* failed = nullptr);
    ~ProgressDisplay();
    ProgressDisplay(const ProgressDisplay&) = delete;
    ProgressDisplay& operator=(const ProgressDisplay&) = delete;

    void stop();

private:
    using Clock = std::chrono::steady_clock;
    void loop();
    void rates(double& elapsed, double& rate, double& eta) const;
    void draw();
    void line();

    std::size_t total_;
    ProgressOptions options_;
    const std::atomic<std::size_t>& done_;
    const std::atomic<std::size_t>* failed_;
    Clock::time_point start_;
    ProgressMode mode_;
    std::thread thread_;
    std::mutex mutex_;
    std::condition_variable cv_;
    bool stopped_ = false;
    bool drew_ = false;
};

}  // namespace partasm::pipeline
