// The procedural furniture generator: determinism, valid geometry (closed, oriented, touching
// where it connects, no interpenetration), copy groups vs extent equivalence, statistics,
// diversity and the data-set files.
#include "pipeline/synth/synth.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <set>
#include <iostream>

#include "pipeline/synth/validate.h"

namespace partasm {
namespace {

using namespace pipeline::synth;

int env_int(const char* name, int fallback) {
    const char* v = std::getenv(name);
    return v ? std::atoi(v) : fallback;
}

class SynthValid : public ::testing::TestWithParam<Category> {};

TEST_P(SynthValid, ShapesAreValid) {
    const int count = env_int("PARTASM_SYNTH_VALIDATE_COUNT", 25);
    int bad_shapes = 0;
    for (int i = 0; i < count; ++i) {
        const SynthShape s = generate_shape(GetParam(), 7, i);
        const auto problems = validate_shape(s);
        if (!problems.empty()) {
            ++bad_shapes;
            if (bad_shapes <= 20) {
                std::string msg = s.id + " (" + s.variant + "):";
                for (const auto& p : problems) msg += "\n  " + p;
                ADD_FAILURE() << msg;
            }
        }
    }
    EXPECT_EQ(bad_shapes, 0) << "of " << count;
}

INSTANTIATE_TEST_SUITE_P(Categories, SynthValid,
                         ::testing::Values(Category::chair, Category::table, Category::lamp, Category::storage,
                                           Category::bed),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace partasm

