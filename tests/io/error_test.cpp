// io/error.h: context added stage by stage, a file name never said twice, exit codes per kind.
#include "io/error.h"

#include <gtest/gtest.h>

namespace partasm {
namespace {

TEST(Error, ContextGoesInFrontOnceAndKeepsTheKind) {
    const Error e(ErrorKind::format, "no triangles");
    const Error a = e.with_context("chair.glb");
    EXPECT_STREQ(a.what(), "chair.glb: no triangles");
    EXPECT_EQ(a.kind(), ErrorKind::format);
    // A message that starts with the file already (an importer's, or "file:LINE: ...") keeps it
    // once; another file in front is still added.
    EXPECT_STREQ(a.with_context("chair.glb").what(), "chair.glb: no triangles");
    EXPECT_STREQ(Error(ErrorKind::format, "chair.obj:31: non-finite coordinate")
                     .with_context("chair.obj")
                     .what(),
                 "chair.obj:31: non-finite coordinate");
    EXPECT_STREQ(a.with_context("batch").what(), "batch: chair.glb: no triangles");
    EXPECT_STREQ(a.with_context("chair").what(), "chair: chair.glb: no triangles");
}

TEST(Error, ExitCodesFollowTheDocumentedPolicy) {
    EXPECT_EQ(exit_code(ErrorKind::usage), 1);
    EXPECT_EQ(exit_code(ErrorKind::input), 2);
    EXPECT_EQ(exit_code(ErrorKind::format), 2);
    EXPECT_EQ(exit_code(ErrorKind::geometry), 3);
    EXPECT_EQ(exit_code(ErrorKind::model), 3);
    EXPECT_EQ(exit_code(ErrorKind::output), 4);
}

}  // namespace
}  // namespace partasm
