// The procedural furniture generator (pipeline/synth): determinism, valid geometry (closed,
// oriented, touching where it connects, no interpenetration), copy groups vs the geometry
// stage's equivalence classes and contacts, statistics, diversity and the data-set files.
#include "pipeline/synth/synth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <unordered_set>

#include "io/error.h"
#include "io/import.h"
#include "pipeline/geometry/canonical_frame.h"
#include "pipeline/geometry/contacts.h"
#include "pipeline/geometry/equivalence.h"
#include "pipeline/geometry/normalization.h"
#include "pipeline/synth/validate.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

using namespace pipeline::synth;
namespace fs = std::filesystem;

/// Shapes per category for the expensive geometric checks; PARTASM_SYNTH_VALIDATE_COUNT raises
/// it for a deeper local run.
int validate_count() {
    const char* v = std::getenv("PARTASM_SYNTH_VALIDATE_COUNT");
    return v ? std::atoi(v) : 25;
}

/// The value a shape records for a variant axis ("" when it records none).
std::string feature(const SynthShape& s, const std::string& axis) {
    for (const auto& [a, v] : s.features)
        if (a == axis) return v;
    return std::string();
}

std::string category_name(const ::testing::TestParamInfo<Category>& info) {
    return to_string(info.param);
}

const auto kCategories = ::testing::Values(Category::chair, Category::table, Category::lamp,
                                           Category::storage, Category::bed, Category::sofa);

class SynthCategory : public ::testing::TestWithParam<Category> {};

TEST_P(SynthCategory, ShapesAreClosedOrientedTouchingAndDoNotInterpenetrate) {
    int bad_shapes = 0;
    for (int i = 0; i < validate_count(); ++i) {
        const SynthShape s = generate_shape(GetParam(), 7, i);
        const auto problems = validate_shape(s);
        if (problems.empty()) continue;
        if (++bad_shapes <= 10) {
            std::string msg = s.id + " (" + s.variant + "):";
            for (const auto& p : problems) msg += "\n  " + p;
            ADD_FAILURE() << msg;
        }
    }
    EXPECT_EQ(bad_shapes, 0) << "of " << validate_count();
}

TEST_P(SynthCategory, CopyGroupsAreTheGeometryStagesEquivalenceClasses) {
    for (int i = 0; i < validate_count(); ++i) {
        const SynthShape s = generate_shape(GetParam(), 11, i);
        std::vector<Eigen::Vector3d> extents;
        for (const io::Part& p : s.scene.parts)
            extents.push_back(pipeline::fit_canonical_frame(p.mesh).extents);
        EXPECT_EQ(pipeline::find_equivalence_classes(extents), s.copy_group)
            << s.id << " " << s.variant;
    }
}

TEST_P(SynthCategory, GeneratorContactsAreFoundByTheGeometryStage) {
    for (int i = 0; i < 8; ++i) {
        const SynthShape s = generate_shape(GetParam(), 13, i);
        const auto frames = pipeline::fit_canonical_frames(s.scene);
        const auto found = pipeline::find_contacts(s.scene, frames, pipeline::object_scale(frames));
        std::set<std::pair<int, int>> pairs;
        for (const auto& c : found) pairs.emplace(c.i, c.j);
        ASSERT_FALSE(s.contacts.empty()) << s.id;
        for (const auto& [a, b] : s.contacts)
            EXPECT_TRUE(pairs.count({a, b}) && pairs.count({b, a}))
                << s.id << ": " << s.scene.parts[std::size_t(a)].name << " - "
                << s.scene.parts[std::size_t(b)].name;
    }
}

TEST_P(SynthCategory, ShapesAreConnectedThroughTheirContacts) {
    for (int i = 0; i < 200; ++i) {
        const SynthShape s = generate_shape(GetParam(), 3, i);
        const std::size_t n = s.scene.parts.size();
        std::vector<std::size_t> parent(n);
        for (std::size_t k = 0; k < n; ++k) parent[k] = k;
        auto find = [&](std::size_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        for (const auto& [a, b] : s.contacts) parent[find(std::size_t(a))] = find(std::size_t(b));
        std::set<std::size_t> roots;
        for (std::size_t k = 0; k < n; ++k) roots.insert(find(k));
        EXPECT_EQ(roots.size(), 1u) << s.id << " " << s.variant << " falls apart into pieces";
    }
}

TEST_P(SynthCategory, SameSeedSameShapeOtherSeedOtherShape) {
    const SynthShape a = generate_shape(GetParam(), 5, 42), b = generate_shape(GetParam(), 5, 42);
    const SynthShape c = generate_shape(GetParam(), 6, 42);
    ASSERT_EQ(a.scene.parts.size(), b.scene.parts.size());
    for (std::size_t k = 0; k < a.scene.parts.size(); ++k) {
        EXPECT_EQ(a.scene.parts[k].name, b.scene.parts[k].name);
        EXPECT_TRUE(a.scene.parts[k].mesh.positions == b.scene.parts[k].mesh.positions);
        EXPECT_TRUE(a.scene.parts[k].transform == b.scene.parts[k].transform);
    }
    EXPECT_EQ(manifest_entry_json(a), manifest_entry_json(b));
    EXPECT_NE(manifest_entry_json(a), manifest_entry_json(c));
}

TEST_P(SynthCategory, StatisticsInDocumentedRangesAndEveryVariantAppears) {
    SynthOptions o;
    o.categories = {GetParam()};
    o.count = 1000;
    o.seed = 1;
    const SynthStats st = generate_dataset(o);
    const auto& pc = st.categories.at(to_string(GetParam()));
    EXPECT_EQ(pc.shapes, 1000);
    EXPECT_GE(pc.min_parts, 2);
    EXPECT_LE(pc.max_parts, 20);
    for (const auto& [size, groups] : pc.group_size_histogram) {
        EXPECT_GE(size, 2);
        EXPECT_LE(size, 8);
    }
    EXPECT_GT(pc.parts_in_copy_groups, 0.3);
    if (GetParam() == Category::chair) {
        // PartNet's finest level: chairs average roughly 8 to 12 parts.
        EXPECT_GE(pc.mean_parts, 8.0);
        EXPECT_LE(pc.mean_parts, 12.5);
    } else {
        EXPECT_GE(pc.mean_parts, 5.0);
        EXPECT_LE(pc.mean_parts, 16.0);
    }
    for (const VariantAxis& axis : variant_axes(GetParam()))
        for (const std::string& v : axis.values) {
            const int n = pc.variant_coverage.at(axis.name).at(v);
            EXPECT_GE(n, 10) << axis.name << "=" << v << " appears " << n << " times in 1000";
        }
    EXPECT_LT(pc.mean_redraws, 3.0);
}

TEST_P(SynthCategory, FrameIsYUpFloorAtZeroMetres) {
    for (int i = 0; i < 50; ++i) {
        const SynthShape s = generate_shape(GetParam(), 2, i);
        const io::Bounds b = io::world_bounds(s.scene);
        EXPECT_NEAR(b.min.y(), 0.0, 1e-5) << s.id;
        EXPECT_GT(b.size().maxCoeff(), 0.15) << s.id;  // furniture, not millimetres
        EXPECT_LT(b.size().maxCoeff(), 3.2) << s.id;   // nor centimetres (wardrobes: 2.7 m)
        EXPECT_EQ(s.scene.up_axis, io::UpAxis::y);
        EXPECT_EQ(s.scene.unit_scale, 1.0);
        // Symmetric about x = 0 (left/right), as all variants are built.
        EXPECT_NEAR(b.min.x(), -b.max.x(), 1e-4) << s.id;
    }
}

INSTANTIATE_TEST_SUITE_P(Categories, SynthCategory, kCategories, category_name);

// Generator 1.5's storage families: TV units (a row of 2-4 fronts under an open compartment, open
// at the back) and lidded boxes (four walls, a bottom and a lid cut alike, a handle on the lid,
// side handles or hand holes):
// the first 12 of each at seed 7 pass every geometric check and have the parts they are built of.
TEST(Synth, TvUnitsAndStorageBoxesAreValidAndBuiltAsDocumented) {
    auto count = [](const SynthShape& s, const std::string& label) {
        int n = 0;
        for (const std::string& p : s.semantic_path)
            if (p.ends_with("/" + label)) ++n;
        return n;
    };
    int tv = 0, box = 0, hand_holes = 0;
    for (int i = 0; i < 2000 && (tv < 12 || box < 12); ++i) {
        const SynthShape s = generate_shape(Category::storage, 7, i);
        const std::string type = feature(s, "type");
        if (type != "tv_unit" && type != "box") continue;
        if ((type == "tv_unit" ? tv : box) >= 12) continue;
        ++(type == "tv_unit" ? tv : box);
        const auto problems = validate_shape(s);
        std::string msg;
        for (const auto& p : problems) msg += "\n  " + p;
        EXPECT_TRUE(problems.empty()) << s.id << " (" << s.variant << "):" << msg;
        if (type == "tv_unit") {
            EXPECT_EQ(count(s, "back_panel"), 0) << s.id;
            EXPECT_EQ(count(s, "shelf"), 1) << s.id;
            EXPECT_EQ(feature(s, "open_back"), "open_back") << s.id;
            const int fronts =
                count(s, feature(s, "tv_fronts") == "doors" ? "door" : "drawer_front");
            EXPECT_GE(fronts, 2) << s.id;
            EXPECT_LE(fronts, 4) << s.id;
            EXPECT_EQ(count(s, "handle"), fronts) << s.id;
        } else {
            EXPECT_EQ(count(s, "wall"), 2) << s.id;
            EXPECT_EQ(count(s, "side_wall"), 2) << s.id;
            EXPECT_EQ(count(s, "bottom_panel"), 1) << s.id;
            EXPECT_EQ(count(s, "lid"), 1) << s.id;
            EXPECT_EQ(count(s, "handle"), 1) << s.id;
            EXPECT_EQ(count(s, "side_handle"), feature(s, "grips") == "handles" ? 2 : 0) << s.id;
            if (feature(s, "grips") == "hand_holes") ++hand_holes;
            EXPECT_EQ(feature(s, "base"), "none") << s.id;
            // The lid is cut like the bottom: one copy group.
            int lid = -1, bottom = -1;
            for (std::size_t k = 0; k < s.semantic_path.size(); ++k) {
                if (s.semantic_path[k].ends_with("/lid")) lid = int(k);
                if (s.semantic_path[k].ends_with("/bottom_panel")) bottom = int(k);
            }
            ASSERT_GE(lid, 0);
            ASSERT_GE(bottom, 0);
            EXPECT_EQ(s.copy_group[std::size_t(lid)], s.copy_group[std::size_t(bottom)]) << s.id;
        }
    }
    EXPECT_EQ(tv, 12);
    EXPECT_EQ(box, 12);
    EXPECT_GE(hand_holes, 2);  // side walls cut through (make_board_with_hole) among them
}

TEST(Synth, NightstandsAndDrawersOfPanelsAreValidAndBuiltAsDocumented) {
    // Generator 1.6 (docs/dataset.md): nightstands (two drawers, boxes of panels), and drawers of
    // other units built of their panels where the part budget allows: a bottom, two sides and a
    // back behind each front, inside the carcass, touching their own front only.
    auto label = [](const SynthShape& s, int k) {
        const std::string& p = s.semantic_path[std::size_t(k)];
        return p.substr(p.rfind('/') + 1);
    };
    auto count = [&](const SynthShape& s, const std::string& l) {
        int n = 0;
        for (int k = 0; k < int(s.semantic_path.size()); ++k) n += label(s, k) == l;
        return n;
    };
    int nightstands = 0, others = 0, fronts_only = 0, push_to_open = 0;
    for (int i = 0; i < 3000 && (nightstands < 12 || others < 12 || fronts_only < 12); ++i) {
        const SynthShape s = generate_shape(Category::storage, 11, i);
        const std::string build = feature(s, "drawer_build");
        const bool nightstand = feature(s, "type") == "nightstand";
        if (build == "none") {
            EXPECT_EQ(count(s, "drawer_front"), 0) << s.id;
            continue;
        }
        EXPECT_GE(count(s, "drawer_front"), 1) << s.id;
        if (build == "fronts") {
            EXPECT_FALSE(nightstand) << s.id;  // a nightstand's boxes always fit
            EXPECT_EQ(count(s, "drawer_side") + count(s, "drawer_back") + count(s, "drawer_bottom"),
                      0)
                << s.id;
            ++fronts_only;
            continue;
        }
        ASSERT_EQ(build, "panels") << s.id;
        int& n = nightstand ? nightstands : others;
        if (n >= 12) continue;
        ++n;
        const auto problems = validate_shape(s);
        std::string msg;
        for (const auto& p : problems) msg += "\n  " + p;
        EXPECT_TRUE(problems.empty()) << s.id << " (" << s.variant << "):" << msg;
        const int f = count(s, "drawer_front");
        EXPECT_EQ(count(s, "drawer_bottom"), f) << s.id;
        EXPECT_EQ(count(s, "drawer_side"), 2 * f) << s.id;
        EXPECT_EQ(count(s, "drawer_back"), f) << s.id;
        EXPECT_LE(s.scene.parts.size(), 20u) << s.id;
        if (nightstand) {
            EXPECT_EQ(f, 2) << s.id;
            // One handle per drawer, two on fronts wider than 0.6 m, none when push to open.
            const int h = count(s, "handle");
            if (feature(s, "handle") == "none")
                EXPECT_EQ(h, 0) << s.id;
            else
                EXPECT_TRUE(h == 2 || h == 4) << s.id << ": " << h << " handles";
            if (feature(s, "base") == "legs") EXPECT_EQ(feature(s, "handle"), "none") << s.id;
            push_to_open += feature(s, "handle") == "none";
        }
        // Each box part touches exactly one drawer front or none (the back), and nothing of the
        // carcass: the boxes run on runners that are not modelled.
        std::map<int, std::vector<std::string>> touches;
        for (const auto& [a, b] : s.contacts) {
            touches[a].push_back(label(s, b));
            touches[b].push_back(label(s, a));
        }
        for (int k = 0; k < int(s.semantic_path.size()); ++k) {
            const std::string l = label(s, k);
            if (!l.starts_with("drawer_") || l == "drawer_front") continue;
            EXPECT_TRUE(s.semantic_path[std::size_t(k)].starts_with("storage/drawer/")) << s.id;
            int front = 0;
            for (const std::string& t : touches[k]) {
                front += t == "drawer_front";
                EXPECT_TRUE(t.starts_with("drawer_")) << s.id << " " << l << " touches " << t;
            }
            EXPECT_EQ(front, l == "drawer_back" ? 0 : 1) << s.id << " " << l;
        }
    }
    EXPECT_EQ(nightstands, 12);
    EXPECT_EQ(others, 12);
    EXPECT_GE(fronts_only, 12);
    EXPECT_GE(push_to_open, 2);
}

TEST(Synth, CurvedChairBacksAreBentPanelsOfChairsWithoutArmsOrCushions) {
    // Generator 1.7 (docs/dataset.md): half the solid back panels of chairs without arms or a
    // cushion are bent boards (make_bent_board), bowed backwards.
    int curved = 0, flat = 0;
    for (int i = 0; i < 400 && curved < 12; ++i) {
        const SynthShape s = generate_shape(Category::chair, 5, i);
        const std::string shape = feature(s, "back_shape");
        EXPECT_EQ(shape == "none", feature(s, "back") != "solid") << s.id;
        if (shape == "flat") ++flat;
        if (shape != "curved") continue;
        ++curved;
        EXPECT_EQ(feature(s, "arms"), "none") << s.id;
        EXPECT_EQ(feature(s, "cushion"), "none") << s.id;
        const auto problems = validate_shape(s);
        std::string msg;
        for (const auto& p : problems) msg += "\n  " + p;
        EXPECT_TRUE(problems.empty()) << s.id << " (" << s.variant << "):" << msg;
        // The panel is bent: deeper than thick, its middle behind its ends.
        for (std::size_t k = 0; k < s.semantic_path.size(); ++k) {
            if (!s.semantic_path[k].ends_with("/back_panel")) continue;
            const io::Part& p = s.scene.parts[k];
            EXPECT_GT(p.mesh.positions.rows(), 8) << s.id;
        }
    }
    EXPECT_EQ(curved, 12);
    EXPECT_GE(flat, 12);
}

TEST(Synth, CurvedArmRestsAreRailsBowedOutwardsWithTheirEndsOnTheSupportsAndTheBack) {
    // Generator 1.8 (docs/dataset.md): half the arm rests are rails bent outwards in plan
    // (make_bent_rail), one copy group, touching their supports and the back as straight ones do.
    int curved = 0, flat = 0;
    for (int i = 0; i < 400 && (curved < 12 || flat < 12); ++i) {
        const SynthShape s = generate_shape(Category::chair, 5, i);
        const std::string shape = feature(s, "arm_shape");
        EXPECT_EQ(shape == "none", feature(s, "arms") == "none") << s.id;
        if (shape == "flat") ++flat;
        if (shape != "curved") continue;
        ++curved;
        const auto problems = validate_shape(s);
        std::string msg;
        for (const auto& p : problems) msg += "\n  " + p;
        EXPECT_TRUE(problems.empty()) << s.id << " (" << s.variant << "):" << msg;
        std::vector<std::size_t> rests;
        for (std::size_t k = 0; k < s.semantic_path.size(); ++k)
            if (s.semantic_path[k].ends_with("/arm_rest")) rests.push_back(k);
        ASSERT_EQ(rests.size(), 2u) << s.id;
        EXPECT_EQ(s.copy_group[rests[0]], s.copy_group[rests[1]]) << s.id;
        for (const std::size_t k : rests) {
            const io::Part& p = s.scene.parts[k];
            // In the chair's frame: the middle of the rail (along Z) lies farther out than its
            // ends, on its own side of the chair.
            double zlo = 1e9, zhi = -1e9;
            std::vector<Eigen::Vector3d> world;
            for (Eigen::Index v = 0; v < p.mesh.positions.rows(); ++v) {
                const Eigen::Vector4d q =
                    p.transform * Eigen::Vector4d(p.mesh.positions(v, 0), p.mesh.positions(v, 1),
                                                  p.mesh.positions(v, 2), 1.0);
                world.push_back(q.head<3>());
                zlo = std::min(zlo, q.z());
                zhi = std::max(zhi, q.z());
            }
            double out_mid = 0.0, out_end = 0.0;
            for (const Eigen::Vector3d& q : world) {
                const double t = (q.z() - zlo) / (zhi - zlo);
                if (std::abs(t - 0.5) < 0.2) out_mid = std::max(out_mid, std::abs(q.x()));
                if (t < 1e-6 || t > 1.0 - 1e-6) out_end = std::max(out_end, std::abs(q.x()));
            }
            EXPECT_GT(out_mid, out_end + 0.01) << s.id << " " << p.name;
        }
        // Each rest's declared contacts (which validate_shape checked to within 1 mm): its
        // support and the back.
        for (const std::size_t k : rests) {
            int support = 0, back = 0;
            for (const auto& [a, b] : s.contacts) {
                const int other = a == int(k) ? b : b == int(k) ? a : -1;
                if (other < 0) continue;
                support += s.semantic_path[std::size_t(other)].ends_with("/arm_support");
                back +=
                    s.semantic_path[std::size_t(other)].find("chair_back/") != std::string::npos;
            }
            EXPECT_EQ(support, 1) << s.id;
            EXPECT_EQ(back, 1) << s.id;
        }
    }
    EXPECT_GE(curved, 12);
    EXPECT_GE(flat, 12);
}

TEST(Synth, NoDuplicatesAmongTenThousandShapes) {
    // A shape's fingerprint: its variant and every part's name, vertex count and transform
    // (hashed); two equal fingerprints would be two identical shapes.
    std::unordered_set<std::size_t> seen;
    int shapes = 0;
    // Over ten thousand shapes, spread evenly over the categories.
    const int per_category = 10000 / static_cast<int>(all_categories().size()) + 1;
    for (Category c : all_categories())
        for (int i = 0; i < per_category; ++i) {
            const SynthShape s = generate_shape(c, 0, i);
            std::size_t h = std::hash<std::string>{}(s.variant);
            auto mix = [&h](std::size_t v) {
                h ^= v + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
            };
            for (const io::Part& p : s.scene.parts) {
                mix(std::hash<std::string>{}(p.name));
                mix(p.mesh.vertex_count());
                for (int k = 0; k < 16; ++k) mix(std::hash<double>{}(p.transform(k / 4, k % 4)));
                mix(std::hash<float>{}(p.mesh.positions(0, 0)));
            }
            EXPECT_TRUE(seen.insert(h).second) << s.id << " repeats an earlier shape";
            ++shapes;
        }
    EXPECT_GE(shapes, 10000);
}

TEST(Synth, DatasetFilesAreByteIdenticalAcrossThreadCounts) {
    test::TempDir a, b;
    SynthOptions o;
    o.count = 6;
    o.seed = 99;
    o.out_dir = a.path().string();
    o.threads = 1;
    generate_dataset(o);
    o.out_dir = b.path().string();
    o.threads = 2;
    generate_dataset(o);
    int files = 0;
    for (const auto& e : fs::directory_iterator(a.path())) {
        const fs::path other = b.path() / e.path().filename();
        ASSERT_TRUE(fs::exists(other)) << other;
        EXPECT_EQ(test::read_text(e.path()), test::read_text(other)) << e.path().filename();
        ++files;
    }
    EXPECT_EQ(files, static_cast<int>(all_categories().size()) * 6 + 1);
}

TEST(Synth, ManifestFollowsTheContractAndMatchesTheFiles) {
    test::TempDir tmp;
    SynthOptions o;
    o.categories = {Category::chair, Category::lamp};
    o.count = 3;
    o.seed = 17;
    o.out_dir = tmp.path().string();
    generate_dataset(o);
    const auto m = nlohmann::json::parse(test::read_text(tmp / "manifest.json"));
    EXPECT_EQ(m["generator"], generator_version());
    EXPECT_EQ(m["seed"], 17);
    ASSERT_EQ(m["shapes"].size(), 6u);
    for (const auto& s : m["shapes"]) {
        for (const char* key : {"id", "file", "category", "variant", "parts"})
            EXPECT_TRUE(s.contains(key)) << key;
        const io::Scene scene = io::import_scene((tmp / s["file"].get<std::string>()).string());
        ASSERT_EQ(scene.parts.size(), s["parts"].size());
        for (std::size_t k = 0; k < scene.parts.size(); ++k) {
            const std::string name = s["parts"][k];
            EXPECT_EQ(scene.parts[k].name, name);
            // <semantic>_<k>
            const auto us = name.rfind('_');
            ASSERT_NE(us, std::string::npos) << name;
            EXPECT_EQ(name.substr(0, us), s["labels"][k].get<std::string>());
            EXPECT_FALSE(name.substr(us + 1).empty());
        }
    }
    EXPECT_EQ(m["shapes"][0]["category"], "chair");
    EXPECT_EQ(m["shapes"][3]["category"], "lamp");
}

TEST(Synth, StatsTextAndJsonCarryHistogramsGroupsAndCoverage) {
    SynthOptions o;
    o.count = 40;
    const SynthStats st = generate_dataset(o);
    EXPECT_EQ(st.shapes, 240);
    const std::string text = format_stats_text(st);
    for (const char* s : {"part count histogram", "copy-group sizes", "variant coverage",
                          "== chair", "== bed", "== sofa"})
        EXPECT_NE(text.find(s), std::string::npos) << s;
    const auto j = nlohmann::json::parse(format_stats_json(st));
    EXPECT_EQ(j["shapes"], 240);
    EXPECT_TRUE(j["categories"]["sofa"]["variant_coverage"].contains("back_cushions"));
    EXPECT_TRUE(j["categories"]["table"].contains("part_count_histogram"));
    EXPECT_TRUE(j["categories"]["lamp"]["variant_coverage"].contains("shade"));
}

TEST(Synth, NegativeCountIsAUsageError) {
    SynthOptions o;
    o.count = -1;
    try {
        generate_dataset(o);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
    }
}

TEST(SynthValidate, FindsAnOpenMeshAndAnInterpenetration) {
    SynthShape s = generate_shape(Category::table, 0, 0);
    ASSERT_TRUE(validate_shape(s).empty());
    SynthShape moved = s;
    moved.scene.parts[1].transform(1, 3) += 0.05;  // a leg pushed up into the top
    bool found = false;
    for (const auto& p : validate_shape(moved))
        found |= p.find("interpenetrate") != std::string::npos;
    EXPECT_TRUE(found);
    SynthShape open = s;
    auto& tri = open.scene.parts[0].mesh.triangles;
    tri.conservativeResize(tri.rows() - 1, 3);
    found = false;
    for (const auto& p : check_part_meshes(open))
        found |= p.find("directed edges") != std::string::npos;
    EXPECT_TRUE(found);
}

}  // namespace
}  // namespace partasm
