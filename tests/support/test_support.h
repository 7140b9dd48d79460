// Shared helpers for partasm's tests: data locations, temporary folders, running the CLI,
// numeric comparisons that print both values.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace partasm::test {

/// tests/data
std::filesystem::path data_dir();
/// ../shared beside the repository; may not exist.
std::filesystem::path shared_dir();
/// Debian's sweethome3d-furniture corpus (scripts/install-deps.sh --data); may not exist.
inline constexpr const char* kRealFurniture = "/usr/share/sweethome3d/furniture";
/// The partasm executable under test.
std::string executable();

/// A fresh, empty folder under the system temp dir, removed at destruction.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

/// Result of running a command.
struct RunResult {
    int exit_code = -1;
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};

/// Runs `partasm <args>` (args already shell-quoted as needed) with a time limit of
/// `timeout_s` seconds; a crash or time-out gives exit_code >= 128.
RunResult run_partasm(const std::string& args, int timeout_s = 120);
/// Runs a shell command the same way.
RunResult run_shell(const std::string& command, int timeout_s = 120);

/// Single-quotes a string for /bin/sh.
std::string shell_quote(const std::string& s);

/// A small preprocessed data set for the script tests: `partasm synth --category C --count N
/// --seed S` into `synth`, then `partasm preprocess` of it into `data` (seed 7). The result of
/// the two commands (exit 0 when both ran).
RunResult make_synth_dataset(const std::filesystem::path& synth, const std::filesystem::path& data,
                             const std::string& category, int count, int seed);

void write_text(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

}  // namespace partasm::test

/// Max-norm comparison of two equally shaped matrices, printing both on failure.
#define EXPECT_MATRIX_NEAR(a, b, tol)                                                              \
    do {                                                                                           \
        const auto& pa_a_ = (a);                                                                   \
        const auto& pa_b_ = (b);                                                                   \
        ASSERT_EQ(pa_a_.rows(), pa_b_.rows());                                                     \
        ASSERT_EQ(pa_a_.cols(), pa_b_.cols());                                                     \
        const double pa_d_ =                                                                       \
            (pa_a_.template cast<double>() - pa_b_.template cast<double>()).cwiseAbs().maxCoeff(); \
        EXPECT_LE(pa_d_, (tol)) << #a " =\n" << pa_a_ << "\n" #b " =\n" << pa_b_;                  \
    } while (0)
