// Progress bars and lines (progress.h).
#include "pipeline/batch/progress.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>

#include "io/error.h"
#include "io/log.h"
#include "pipeline/duration.h"

namespace partasm::pipeline {

ProgressMode parse_progress_mode(const std::string& text) {
    if (text == "auto") return ProgressMode::automatic;
    if (text == "bar") return ProgressMode::bar;
    if (text == "lines") return ProgressMode::lines;
    if (text == "none") return ProgressMode::none;
    throw Error(ErrorKind::usage, "unknown progress mode '" + text + "' (auto, bar, lines, none)");
}

ProgressDisplay::ProgressDisplay(std::size_t total, ProgressOptions options,
                                 const std::atomic<std::size_t>& done,
                                 const std::atomic<std::size_t>* failed)
    : total_(total),
      options_(std::move(options)),
      done_(done),
      failed_(failed),
      start_(Clock::now()),
      mode_(options_.mode) {
    if (mode_ == ProgressMode::automatic)
        mode_ = io::stderr_is_tty() ? ProgressMode::bar : ProgressMode::lines;
    if (mode_ == ProgressMode::none || total_ == 0) return;
    thread_ = std::thread([this] { loop(); });
}

ProgressDisplay::~ProgressDisplay() { stop(); }

void ProgressDisplay::stop() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stopped_) return;
        stopped_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    // The bar, complete, once more (also when the job ended before its first redraw).
    if (mode_ == ProgressMode::bar && total_ > 0) {
        draw();
        std::fputc('\n', stderr);
        std::fflush(stderr);
    }
}

void ProgressDisplay::loop() {
    const auto period = mode_ == ProgressMode::bar
                            ? std::chrono::milliseconds(200)
                            : std::chrono::milliseconds(static_cast<long long>(
                                  std::max(0.05, options_.interval_s) * 1000));
    std::unique_lock<std::mutex> lock(mutex_);
    while (!cv_.wait_for(lock, period, [this] { return stopped_; })) {
        if (mode_ == ProgressMode::bar)
            draw();
        else
            line();
    }
}

void ProgressDisplay::rates(double& elapsed, double& rate, double& eta) const {
    elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const std::size_t d = done_.load();
    rate = elapsed > 0 ? d / elapsed : 0.0;
    eta = rate > 0 ? (total_ - std::min(d, total_)) / rate : -1.0;
}

void ProgressDisplay::draw() {
    double elapsed, rate, eta;
    rates(elapsed, rate, eta);
    const std::size_t d = std::min(done_.load(), total_);
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * d / std::max<std::size_t>(total_, 1));
    std::string bar(static_cast<std::size_t>(filled), '=');
    if (filled < kWidth) bar += '>';
    bar.resize(kWidth, ' ');
    const std::string failed =
        failed_ ? fmt::format(", {} failed", failed_->load()) : std::string();
    std::fprintf(stderr, "\r%s[%s] %zu/%zu %s, %.1f/s%s, ETA %s   ", options_.prefix.c_str(),
                 bar.c_str(), d, total_, options_.unit.c_str(), rate, failed.c_str(),
                 eta < 0 ? "?" : format_duration(eta).c_str());
    std::fflush(stderr);
    drew_ = true;
}

void ProgressDisplay::line() {
    double elapsed, rate, eta;
    rates(elapsed, rate, eta);
    const std::string failed =
        failed_ ? fmt::format(", {} failed", failed_->load()) : std::string();
    spdlog::info("{}{}/{} {} ({:.1f}/s{}, elapsed {}, ETA {})", options_.prefix,
                 std::min(done_.load(), total_), total_, options_.unit, rate, failed,
                 format_duration(elapsed), eta < 0 ? "?" : format_duration(eta));
}

}  // namespace partasm::pipeline
