// io/shape_record.h: permute_parts.
#include <gtest/gtest.h>

#include "io/error.h"
#include "io/shape_record.h"

namespace partasm {
namespace {

io::ShapeRecord three_parts() {
    io::ShapeRecord r;
    r.shape_id = "s";
    r.part_names = {"a", "b", "c"};
    r.part_labels = {"seat", "leg", "leg"};
    for (int i = 0; i < 3; ++i) {
        r.points.push_back(io::PointMatrix::Constant(2, 3, float(i)));
        r.normals.push_back(io::PointMatrix::Constant(2, 3, float(10 + i)));
    }
    r.poses = io::PoseMatrix::Zero(3, 7);
    for (int i = 0; i < 3; ++i) r.poses(i, 0) = float(i);
    r.equivalence = {0, 1, 1};
    r.contacts = io::ContactMatrix::Zero(9, 4);
    r.contacts.row(r.contact_row(0, 2)) << 1, 0.5f, 0, 0;  // a touches c
    r.contacts.row(r.contact_row(2, 0)) << 1, -0.5f, 0, 0;
    return r;
}

TEST(ShapeRecord, PermutePartsMovesEveryPerPartField) {
    const io::ShapeRecord r = three_parts();
    const io::ShapeRecord p = io::permute_parts(r, {2, 0, 1});  // c, a, b
    EXPECT_EQ(p.part_names, (std::vector<std::string>{"c", "a", "b"}));
    EXPECT_EQ(p.part_labels, (std::vector<std::string>{"leg", "seat", "leg"}));
    EXPECT_EQ(p.points[0](0, 0), 2.0f);
    EXPECT_EQ(p.normals[1](0, 0), 10.0f);
    EXPECT_EQ(p.poses(2, 0), 1.0f);
    // Classes renumbered in order of first appearance: c (class of b, c) first.
    EXPECT_EQ(p.equivalence, (std::vector<std::int32_t>{0, 1, 0}));
    // Both axes of the contacts follow: (c, a) is row (0, 1) now.
    EXPECT_EQ(p.contacts(p.contact_row(0, 1), 1), -0.5f);
    EXPECT_EQ(p.contacts(p.contact_row(1, 0), 1), 0.5f);
    EXPECT_EQ(p.contacts.col(0).sum(), 2.0f);
    io::validate_shape_record(p);
    // Identity and inverse give the record back.
    EXPECT_EQ(io::permute_parts(r, {0, 1, 2}).part_names, r.part_names);
    const io::ShapeRecord back = io::permute_parts(p, {1, 2, 0});
    EXPECT_EQ(back.part_names, r.part_names);
    EXPECT_EQ(back.contacts, r.contacts);
    EXPECT_EQ(back.equivalence, r.equivalence);
}

TEST(ShapeRecord, PermutePartsRefusesWhatIsNotAPermutation) {
    const io::ShapeRecord r = three_parts();
    for (const std::vector<std::size_t>& bad :
         {std::vector<std::size_t>{0, 1}, std::vector<std::size_t>{0, 1, 1},
          std::vector<std::size_t>{0, 1, 3}}) {
        try {
            io::permute_parts(r, bad);
            FAIL();
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::usage);
            EXPECT_NE(std::string(e.what()).find("s: "), std::string::npos);
        }
    }
}

}  // namespace
}  // namespace partasm
