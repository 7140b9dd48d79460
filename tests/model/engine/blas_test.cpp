// model/engine/blas.h: sgemm through the run-time loaded OpenBLAS, its FLOP counter and kernel
// name.
#include "model/engine/blas.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace partasm::model::blas {
namespace {

TEST(Blas, SgemmIsRowMajorWithTransposesAndCountsTwoMnkFlops) {
    // A (2 x 3), B^T given as (4 x 3): Y (2 x 4) = A B.
    const std::vector<float> a = {1, 2, 3, 4, 5, 6};
    const std::vector<float> bt = {1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
    std::vector<float> y(8, 100.0f);
    const std::uint64_t before = sgemm_flops();
    sgemm_row_major(false, true, 2, 4, 3, 1.0f, a.data(), 3, bt.data(), 3, 0.0f, y.data(), 4);
    EXPECT_EQ(sgemm_flops() - before, 2u * 2u * 4u * 3u);
    EXPECT_EQ(y, (std::vector<float>{1, 2, 3, 6, 4, 5, 6, 15}));
}

TEST(Blas, TheFlopCounterAddsUpOverThreads) {
    const std::vector<float> a(16 * 8, 1.0f), b(8 * 4, 1.0f);
    const std::uint64_t before = sgemm_flops();
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&] {
            std::vector<float> y(16 * 4);
            for (int i = 0; i < 50; ++i)
                sgemm_row_major(false, false, 16, 4, 8, 1.0f, a.data(), 8, b.data(), 4, 0.0f,
                                y.data(), 4);
        });
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(sgemm_flops() - before, 4u * 50u * 2u * 16u * 4u * 8u);
}

TEST(Blas, NamesItsKernels) {
    const std::string name = kernel_name();
    EXPECT_FALSE(name.empty());
    EXPECT_EQ(name.find('\n'), std::string::npos);
}

}  // namespace
}  // namespace partasm::model::blas
