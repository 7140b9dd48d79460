// bench/cpu_kernels.sh: the benchmarks' one kernel choice follows the CPU's own flags and never
// picks an AVX-512 kernel for a CPU without AVX-512 (the crash of the performance issue).
#include <gtest/gtest.h>

#include <string>

#include "tests/support/test_support.h"

namespace partasm {
namespace {

// ENGINE_ENV and the summary line cpu_kernels.sh gives for a /proc/cpuinfo with these flags.
std::string kernels_for(const std::string& flags, const std::string& preset = "") {
    test::TempDir dir;
    test::write_text(dir / "cpuinfo",
                     "processor\t: 0\nmodel name\t: Test CPU\nflags\t\t: " + flags + "\n\n");
    const std::string cmd =
        std::string(preset.empty() ? "unset OPENBLAS_CORETYPE; "
                                   : "OPENBLAS_CORETYPE=" + preset + " ") +
        "PARTASM_CPUINFO=" + test::shell_quote((dir / "cpuinfo").string()) + " sh -c '. " +
        test::shell_quote(std::string(PARTASM_SOURCE_DIR) + "/bench/cpu_kernels.sh") +
        " && echo \"ENGINE_ENV=$ENGINE_ENV\"'";
    const test::RunResult r = test::run_shell(cmd, 60);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
}

TEST(BenchCpuKernels, AnAvx2OnlyCpuGetsOpenBlasOwnDetection) {
    const std::string out = kernels_for("fpu sse4_2 avx avx2 fma bmi2");
    EXPECT_NE(out.find("== cpu: Test CPU;"), std::string::npos) << out;
    EXPECT_NE(out.find("SIMD: sse4_2 avx avx2 fma;"), std::string::npos) << out;
    EXPECT_NE(out.find("\nENGINE_ENV=\n"), std::string::npos) << out;
    EXPECT_EQ(out.find("SkylakeX"), std::string::npos) << out;
}

TEST(BenchCpuKernels, AvxFiveTwelveNeedsAllOfFBwDqVl) {
    EXPECT_NE(kernels_for("avx2 fma avx512f avx512dq avx512bw avx512vl")
                  .find("ENGINE_ENV=OPENBLAS_CORETYPE=SkylakeX"),
              std::string::npos);
    // AVX-512 F without BW (Xeon Phi): not SkylakeX.
    EXPECT_NE(kernels_for("avx2 fma avx512f avx512cd").find("\nENGINE_ENV=\n"), std::string::npos);
}

TEST(BenchCpuKernels, APresetKernelWins) {
    EXPECT_NE(kernels_for("avx2 fma avx512f avx512dq avx512bw avx512vl", "Haswell")
                  .find("ENGINE_ENV=OPENBLAS_CORETYPE=Haswell"),
              std::string::npos);
}

}  // namespace
}  // namespace partasm
