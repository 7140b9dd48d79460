// Kit -> assembly with known poses, composition, placement, limits, selection among samples.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>
#include <filesystem>
#include <map>

#include "io/assembly_report.h"
#include "io/error.h"
#include "io/export.h"
#include "io/import.h"
#include "pipeline/assembly/assembly.h"
#include "pipeline/assembly/kit.h"
#include "pipeline/assembly/score.h"
#include "pipeline/assembly/pose_provider.h"
#include "pipeline/geometry/scramble.h"
#include "pipeline/stage_error.h"
#include "tests/support/fixtures.h"
#include "tests/support/test_support.h"

namespace partasm {
namespace {

using pipeline::AssembleOptions;
using pipeline::KnownPoseProvider;

pipeline::ScrambledScene scrambled_chair(std::uint64_t seed = 7) {
    return pipeline::scramble_scene(test::make_chair_scene(), seed);
}

KnownPoseProvider truth_provider(const pipeline::ScrambledScene& s) {
    std::map<std::string, Eigen::Matrix4d> m;
    for (std::size_t i = 0; i < s.kit.parts.size(); ++i)
        m[s.kit.parts[i].name] = s.kit_to_assembled[i];
    return KnownPoseProvider("truth", m);
}

AssembleOptions fast_options() {
    AssembleOptions o;
    o.kit.points = 200;
    return o;
}

// A provider that returns given candidate pose sets (for selection tests).
class FixedCandidates : public pipeline::PoseProvider {
public:
    explicit FixedCandidates(std::vector<io::PoseMatrix> c, std::size_t max_parts = 0)
        : candidates_(std::move(c)), max_parts_(max_parts) {}
    std::string name() const override { return "candidates"; }
    std::size_t max_parts() const override { return max_parts_; }
    std::vector<io::PoseMatrix> predict(const pipeline::PreparedKit&,
                                        const pipeline::PoseRequest&) override {
        return candidates_;
    }

private:
    std::vector<io::PoseMatrix> candidates_;
    std::size_t max_parts_;
};

TEST(PoseMatrix, RoundTripsRigidTransforms) {
    const Eigen::Matrix4d m = test::make_transform({1, 2, 3}, 2.5, {0.1, -0.2, 0.3});
    EXPECT_MATRIX_NEAR(pipeline::pose_to_matrix(pipeline::matrix_to_pose(m)), m, 1e-6);
    EXPECT_GE(pipeline::matrix_to_pose(m)(3), 0.0f);
}

TEST(PrepareKit, RecordFollowsTheDatasetConventions) {
    const auto s = scrambled_chair();
    pipeline::KitOptions o;
    o.points = 100;
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, o);
    ASSERT_EQ(k.part_count(), 6u);
    EXPECT_NO_THROW(io::validate_shape_record(k.record));
    // Largest canonical extent over the parts: the leg's and back's 0.45 m (the square seat's
    // in-plane axes follow its edges, docs/geometry.md, so its box stays 0.44 m).
    EXPECT_NEAR(k.record.scale, 0.45, 1e-4);
    // The four identical legs share a class, the seat is not one of them.
    EXPECT_EQ(k.record.equivalence[0], k.record.equivalence[3]);
    EXPECT_NE(k.record.equivalence[0], k.record.equivalence[4]);
    // Canonical clouds are centred near the origin, normalized: a leg fits in half its extent.
    EXPECT_LE(k.record.points[0].cwiseAbs().maxCoeff(), 0.5f + 1e-3f);
    // Kit poses map canonical points back onto the kit geometry.
    for (std::size_t i = 0; i < 6; ++i) {
        const Eigen::Matrix4d c = k.canonical_to_kit[i];
        EXPECT_NEAR(Eigen::Matrix3d(c.topLeftCorner<3, 3>()).determinant(), 1.0, 1e-9);
        const Eigen::Vector3d centre_kit = c.topRightCorner<3, 1>();
        const io::Bounds b = io::world_bounds(s.kit.parts[i]);
        EXPECT_LE((centre_kit - b.center()).norm(), 0.05) << s.kit.parts[i].name;
    }
    EXPECT_EQ(k.record.contacts.rows(), 36);
    EXPECT_EQ(k.record.contacts.cwiseAbs().maxCoeff(), 0.0f);
    // The file's units travel with the kit (the template library reads its size in metres):
    // none said here; a centimetre file's 0.01 where it says so, the scale still in file units.
    EXPECT_EQ(k.unit_scale, s.kit.unit_scale);
    io::Scene cm = s.kit;
    cm.unit_scale = 0.01;
    const pipeline::PreparedKit kc = pipeline::prepare_kit(cm, o);
    EXPECT_DOUBLE_EQ(kc.unit_scale, 0.01);
    EXPECT_DOUBLE_EQ(kc.record.scale, k.record.scale);
}

TEST(PrepareKit, EmptyKitIsAFormatError) {
    try {
        pipeline::prepare_kit(io::Scene{});
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
    }
}

TEST(Assemble, KnownPosesRestoreTheAssemblyWithOriginalMeshes) {
    const io::Scene original = test::make_chair_scene();
    const auto s = scrambled_chair();
    KnownPoseProvider provider = truth_provider(s);
    AssembleOptions o = fast_options();
    o.placement = pipeline::Placement::centre;
    const pipeline::AssemblyResult r = pipeline::assemble_kit(s.kit, provider, o);
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, o.kit);
    const Eigen::Vector3d c = provider.known_assembly_centre(k);
    ASSERT_EQ(r.assembled.parts.size(), original.parts.size());
    for (std::size_t i = 0; i < original.parts.size(); ++i) {
        const io::Part& a = r.assembled.parts[i];
        EXPECT_EQ(a.name, original.parts[i].name);
        // The original mesh and materials travel unchanged; only the transform is new.
        EXPECT_EQ(a.mesh.positions, original.parts[i].mesh.positions);
        EXPECT_EQ(a.materials.size(), original.parts[i].materials.size());
        Eigen::Matrix4d expected = original.parts[i].transform;
        expected.topRightCorner<3, 1>() -= c;
        EXPECT_MATRIX_NEAR(a.transform, expected, 1e-5);
        // matrix maps kit coordinates to assembled ones.
        EXPECT_MATRIX_NEAR(r.kit_to_assembled[i] * s.kit.parts[i].transform, a.transform, 1e-12);
    }
    EXPECT_EQ(r.assembled.up_axis, io::UpAxis::y);
    EXPECT_EQ(r.model, "truth");
    EXPECT_TRUE(r.scores.empty());
}

TEST(Assemble, FloorPlacementStandsOnTheOrigin) {
    const auto s = scrambled_chair();
    KnownPoseProvider provider = truth_provider(s);
    const pipeline::AssemblyResult r = pipeline::assemble_kit(s.kit, provider, fast_options());
    const io::Bounds b = io::world_bounds(r.assembled);
    EXPECT_NEAR(b.min.y(), 0.0, 1e-9);
    EXPECT_NEAR(b.center().x(), 0.0, 1e-9);
    EXPECT_NEAR(b.center().z(), 0.0, 1e-9);
    // The chair fixture stands on y = 0 centred in x, z already: floor placement gives it back.
    const io::Scene original = test::make_chair_scene();
    for (std::size_t i = 0; i < original.parts.size(); ++i)
        EXPECT_MATRIX_NEAR(r.assembled.parts[i].transform, original.parts[i].transform, 1e-5);
}

TEST(Assemble, DeterministicForASeed) {
    const auto s = scrambled_chair();
    KnownPoseProvider provider = truth_provider(s);
    const auto a = pipeline::assemble_kit(s.kit, provider, fast_options());
    const auto b = pipeline::assemble_kit(s.kit, provider, fast_options());
    for (std::size_t i = 0; i < a.kit_to_assembled.size(); ++i)
        EXPECT_EQ(a.kit_to_assembled[i], b.kit_to_assembled[i]);
    EXPECT_EQ(a.classes, b.classes);
}

TEST(Assemble, ComposesPredictedPosesWithCanonicalFrames) {
    // A provider pose p maps canonical -> normalized assembled; the part's canonical centre must
    // land at scale * t and its axes at R.
    const auto s = scrambled_chair(3);
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, fast_options().kit);
    io::PoseMatrix poses(6, 7);
    for (int i = 0; i < 6; ++i)
        poses.row(i) = pipeline::matrix_to_pose(
            test::make_transform({0, 1, 1}, 0.3 * i, {0.1 * i, 0.5, -0.2}));
    FixedCandidates provider({poses});
    AssembleOptions o = fast_options();
    o.placement = pipeline::Placement::centre;
    const auto r = pipeline::assemble_kit(s.kit, provider, o);
    for (std::size_t i = 0; i < 6; ++i) {
        const Eigen::Matrix4d canonical_in_assembly = r.kit_to_assembled[i] * k.canonical_to_kit[i];
        Eigen::Matrix4d expected = pipeline::pose_to_matrix(poses.row(Eigen::Index(i)));
        expected.topRightCorner<3, 1>() *= k.record.scale;
        EXPECT_MATRIX_NEAR(canonical_in_assembly, expected, 1e-9);
    }
}

TEST(Assemble, KitsOverTheModelLimitAreRefusedClearly) {
    const auto s = scrambled_chair();
    FixedCandidates provider({io::PoseMatrix::Zero(6, 7)}, 5);
    try {
        pipeline::assemble_kit(s.kit, provider, fast_options());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::input);
        EXPECT_NE(std::string(e.what()).find("6 parts"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("at most 5"), std::string::npos) << e.what();
    }
}

TEST(Assemble, FixedPartsNeedAnInProcessDecoder) {
    const auto s = scrambled_chair();
    KnownPoseProvider provider = truth_provider(s);
    AssembleOptions o = fast_options();
    o.fixed = {"seat"};
    try {
        pipeline::assemble_kit(s.kit, provider, o);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
    }
    o.fixed = {"no_such_part"};
    try {
        pipeline::assemble_kit(s.kit, provider, o);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::input);
        EXPECT_NE(std::string(e.what()).find("no_such_part"), std::string::npos);
    }
}

TEST(Assemble, BadProviderOutputIsAModelError) {
    const auto s = scrambled_chair();
    FixedCandidates wrong_count({io::PoseMatrix::Zero(5, 7)});
    try {
        pipeline::assemble_kit(s.kit, wrong_count, fast_options());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::model);
    }
    io::PoseMatrix nan = io::PoseMatrix::Zero(6, 7);
    nan(0, 0) = std::numeric_limits<float>::quiet_NaN();
    FixedCandidates not_finite({nan});
    EXPECT_THROW(pipeline::assemble_kit(s.kit, not_finite, fast_options()), Error);
}

// Truth poses of the scrambled chair in its normalized space.
io::PoseMatrix truth_poses(const pipeline::ScrambledScene& s, const pipeline::PreparedKit& k) {
    KnownPoseProvider provider = truth_provider(s);
    return provider.predict(k, {}).front();
}

TEST(AssemblyScore, TruthIsConnectedWithoutInterpenetration) {
    const auto s = scrambled_chair();
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, {});
    const pipeline::AssemblyScore t = pipeline::score_assembly(k, truth_poses(s, k));
    EXPECT_EQ(t.penetrating_pairs, 0);
    EXPECT_EQ(t.components, 1);
    // Every leg touches the seat, the back touches the seat.
    EXPECT_GE(t.contact_pairs, 5);
}

// The posed points of part i (normalized units).
Eigen::MatrixX3d posed_points(const pipeline::PreparedKit& k, const io::PoseMatrix& poses,
                              std::size_t i) {
    const Eigen::Matrix4d m = pipeline::pose_to_matrix(poses.row(Eigen::Index(i)));
    return (k.record.points[i].cast<double>() * m.topLeftCorner<3, 3>().transpose()).rowwise() +
           m.topRightCorner<3, 1>().transpose();
}

// A floating back and a seat sunk through the legs are worse than the truth by every rule. The
// gaps are point-set distances: in the truth every part touches another (a gap of about the
// sampling spacing); the floating back is as far from the rest as a brute-force search says, and
// it is the largest gap. The sunk seat has a penetration depth that the truth does not.
TEST(AssemblyScore, SinkingAPartOrLettingItFloatIsWorse) {
    const auto s = scrambled_chair();
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, {});
    const io::PoseMatrix truth = truth_poses(s, k);
    io::PoseMatrix floating = truth, sunk = truth;
    floating(5, 2) += 2.0f;                     // back 2 normalized units away
    sunk(4, 1) -= float(0.2 / k.record.scale);  // seat 0.2 m down, through the legs
    const auto st = pipeline::score_assembly(k, truth);
    const auto sf = pipeline::score_assembly(k, floating);
    const auto ss = pipeline::score_assembly(k, sunk);
    EXPECT_EQ(sf.components, 2);
    EXPECT_GE(ss.penetrating_pairs, 1) << "inside fraction " << ss.inside_fraction;
    EXPECT_EQ(st.penetrating_pairs, 0) << "inside fraction " << st.inside_fraction;
    EXPECT_TRUE(pipeline::better_assembly(st, sf));
    EXPECT_TRUE(pipeline::better_assembly(st, ss));
    EXPECT_EQ(pipeline::select_assembly({sf, ss, st}, pipeline::SelectionRule::defects_only), 2);
    EXPECT_EQ(pipeline::select_assembly({st, st}, pipeline::SelectionRule::defects_only),
              0);  // ties keep the first

    EXPECT_LT(st.max_gap, 0.05);
    EXPECT_LE(st.mean_gap, st.max_gap);
    EXPECT_LT(st.max_penetration, 0.02);
    const Eigen::MatrixX3d back = posed_points(k, floating, 5);
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < 5; ++j) {
        const Eigen::MatrixX3d other = posed_points(k, floating, j);
        for (Eigen::Index a = 0; a < back.rows(); ++a)
            nearest =
                std::min(nearest, (other.rowwise() - back.row(a)).rowwise().norm().minCoeff());
    }
    EXPECT_GT(nearest, 1.0);
    EXPECT_NEAR(sf.max_gap, nearest, 1e-5);
    EXPECT_GT(sf.mean_gap, nearest / 6.0 - 1e-6);  // the back's share of the mean over 6 parts
    EXPECT_GT(ss.max_penetration, st.max_penetration + 0.01);
    EXPECT_GE(ss.max_penetration, pipeline::SelectionOptions{}.penetration_depth);
}

// The test chair is left-right symmetric: its truth mirrors onto itself in the plane x = 0 of
// the normalized space; one leg pushed sideways or back breaks that, the whole chair moved
// along z does not.
TEST(AssemblyScore, MirrorAsymmetrySeesSidewaysMoves) {
    const auto s = scrambled_chair();
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, {});
    const io::PoseMatrix truth = truth_poses(s, k);
    io::PoseMatrix sideways = truth, backwards = truth;
    sideways(0, 0) += 0.3f;
    backwards(0, 2) += 0.3f;
    const double t = pipeline::score_assembly(k, truth).asymmetry;
    const double x = pipeline::score_assembly(k, sideways).asymmetry;
    const double z = pipeline::score_assembly(k, backwards).asymmetry;
    EXPECT_LT(t, 1e-3);  // sampling noise only: 64 probes per part against the other points
    EXPECT_GT(x, 10 * t + 1e-3);
    EXPECT_GT(z, 10 * t) << "moving one leg back breaks the symmetry too (its twin stays)";
    // Moving a whole symmetric assembly along z keeps it symmetric.
    io::PoseMatrix shifted = truth;
    shifted.col(2).array() += 0.2f;
    EXPECT_NEAR(pipeline::score_assembly(k, shifted).asymmetry, t, 1e-6);
}

TEST(AssemblyScore, SymmetryRuleKeepsCandidateZeroUnlessClearlyMoreSymmetric) {
    const auto with = [](double a) {
        pipeline::AssemblyScore s;
        s.asymmetry = a;
        return s;
    };
    const auto rule = pipeline::SelectionRule::symmetry;
    const pipeline::SelectionOptions o;  // margin 0.3 on log(asymmetry + 1e-4)
    EXPECT_EQ(pipeline::select_assembly({with(1e-3), with(0.9e-3)}, rule, o),
              0);  // 10 % better: not enough
    EXPECT_EQ(pipeline::select_assembly({with(1e-3), with(0.5e-3), with(0.6e-3)}, rule, o), 1);
    EXPECT_EQ(pipeline::select_assembly({with(1e-6), with(1e-8)}, rule, o), 0);  // below the floor
    EXPECT_EQ(pipeline::select_assembly({with(1e-3), with(0.5e-3), with(0.1e-3)}, rule, o), 2);
    pipeline::SelectionOptions no_margin = o;
    no_margin.symmetry_margin = 0;
    EXPECT_EQ(pipeline::select_assembly({with(1e-3), with(0.9e-3)}, rule, no_margin), 1);
    EXPECT_EQ(pipeline::select_assembly({}, rule, o), 0);
}

// Agreement: identical candidates agree on every part; a candidate with one leg moved loses
// that part's votes; swapping two equivalent legs changes nothing.
TEST(AssemblyScore, AgreementCountsPartsPlacedAlikeUpToEquivalence) {
    const auto s = scrambled_chair();
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, fast_options().kit);
    const io::PoseMatrix truth = truth_poses(s, k);
    const std::size_t n = k.part_count();
    // Two legs of one class (the chair's four legs are copies).
    int a = -1, b = -1;
    for (std::size_t i = 0; i < n && b < 0; ++i)
        for (std::size_t j = i + 1; j < n; ++j)
            if (k.record.equivalence[i] == k.record.equivalence[j]) {
                a = int(i), b = int(j);
                break;
            }
    ASSERT_GE(b, 0) << "the test chair has equivalent parts";
    io::PoseMatrix swapped = truth, moved = truth;
    swapped.row(a) = truth.row(b);
    swapped.row(b) = truth.row(a);
    moved(a, 0) += 0.5f;
    const auto same = pipeline::score_candidates(k, {truth, swapped});
    EXPECT_DOUBLE_EQ(same[0].agreement, 1.0);
    EXPECT_DOUBLE_EQ(same[1].agreement, 1.0);
    const auto sc = pipeline::score_candidates(k, {truth, truth, moved});
    // truth: the other truth agrees on all n parts, `moved` on n - 1 of them.
    EXPECT_DOUBLE_EQ(sc[0].agreement, double(2 * n - 1) / double(2 * n));
    EXPECT_DOUBLE_EQ(sc[2].agreement, double(2 * n - 2) / double(2 * n));
    EXPECT_EQ(pipeline::select_assembly({sc[2], sc[0]}, pipeline::SelectionRule::consensus), 1);
    // The per-candidate scores are score_assembly's, and agreement can be skipped.
    const auto plain = pipeline::score_candidates(k, {truth, moved}, {}, false);
    EXPECT_EQ(plain[1].penetrating_pairs, pipeline::score_assembly(k, moved).penetrating_pairs);
    EXPECT_DOUBLE_EQ(plain[1].asymmetry, pipeline::score_assembly(k, moved).asymmetry);
    EXPECT_EQ(plain[0].agreement, 0.0);
}

TEST(AssemblyScore, RuleNamesRoundTrip) {
    for (const pipeline::SelectionRule r : pipeline::all_selection_rules())
        EXPECT_EQ(pipeline::parse_selection_rule(pipeline::to_string(r)), r);
    EXPECT_EQ(pipeline::all_selection_rules().front(), pipeline::SelectionOptions{}.rule);
    try {
        pipeline::parse_selection_rule("best");
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::usage);
        EXPECT_NE(std::string(e.what()).find("symmetry"), std::string::npos);
    }
}

// The k-d tree scoring agrees with a brute-force scan over all point pairs (random candidates
// around the truth: contacts, penetrations and components alike).
TEST(AssemblyScore, MatchesABruteForceScan) {
    const auto s = scrambled_chair();
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, fast_options().kit);
    const io::PoseMatrix truth = truth_poses(s, k);
    const pipeline::SelectionOptions o;
    std::mt19937 rng(5);
    std::normal_distribution<float> noise(0.0f, 0.03f);
    for (int trial = 0; trial < 8; ++trial) {
        io::PoseMatrix p = truth;
        for (Eigen::Index i = 0; i < p.rows(); ++i)
            for (int c = 0; c < 3; ++c) p(i, c) += trial == 0 ? 0.0f : noise(rng);
        if (trial >= 6) p(trial - 5, 1) -= 1.5f;  // a leg far below: its gap is measured too
        // Brute force: every point of one part against every point of the other.
        const std::size_t n = k.part_count();
        std::vector<Eigen::MatrixX3d> pts(n), nrm(n);
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Matrix4d m = pipeline::pose_to_matrix(p.row(Eigen::Index(i)));
            pts[i] = posed_points(k, p, i);
            nrm[i] = k.record.normals[i].cast<double>() * m.topLeftCorner<3, 3>().transpose();
        }
        int contacts = 0, penetrating = 0;
        double deepest = 0.0;
        std::vector<double> nearest(n, 1e300);
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j) {
                double dmin = 1e300;
                int inside[2] = {0, 0};
                double pair_deepest = 0.0;
                for (int dir = 0; dir < 2; ++dir) {
                    const auto& a = dir ? pts[j] : pts[i];
                    const auto& b = dir ? pts[i] : pts[j];
                    const auto& bn = dir ? nrm[i] : nrm[j];
                    const Eigen::Vector3d lo = b.colwise().minCoeff(), hi = b.colwise().maxCoeff();
                    for (Eigen::Index q = 0; q < a.rows(); ++q) {
                        Eigen::Index best = 0;
                        dmin = std::min(
                            dmin, (b.rowwise() - a.row(q)).rowwise().squaredNorm().minCoeff(&best));
                        const Eigen::Vector3d x = a.row(q).transpose();
                        const double behind =
                            -(x - b.row(best).transpose()).dot(bn.row(best).transpose());
                        if (q < o.probe_points && (x.array() >= lo.array()).all() &&
                            (x.array() <= hi.array()).all() && behind > o.penetration_depth) {
                            ++inside[dir];
                            pair_deepest = std::max(pair_deepest, behind);
                        }
                    }
                }
                nearest[i] = std::min(nearest[i], dmin);
                nearest[j] = std::min(nearest[j], dmin);
                contacts += dmin < o.contact_threshold;
                const int probes = std::min<int>(o.probe_points, int(pts[i].rows()));
                penetrating += inside[0] > o.penetration_fraction * probes ||
                               inside[1] > o.penetration_fraction * probes;
                // The score measures penetration only for pairs whose boxes are within the contact
                // reach, and a probe is inside only within the other's box: the same pairs.
                deepest = std::max(deepest, pair_deepest);
            }
        double mean_gap = 0.0, max_gap = 0.0;
        for (double d : nearest) {
            mean_gap += std::sqrt(d) / double(n);
            max_gap = std::max(max_gap, std::sqrt(d));
        }
        const pipeline::AssemblyScore sc = pipeline::score_assembly(k, p, o);
        EXPECT_EQ(sc.contact_pairs, contacts) << "trial " << trial;
        EXPECT_EQ(sc.penetrating_pairs, penetrating) << "trial " << trial;
        // The tree search runs in float, the brute force in double.
        EXPECT_NEAR(sc.mean_gap, mean_gap, 1e-4) << "trial " << trial;
        EXPECT_NEAR(sc.max_gap, max_gap, 1e-4) << "trial " << trial;
        EXPECT_NEAR(sc.max_penetration, deepest, 1e-4) << "trial " << trial;
        if (trial >= 6) EXPECT_GT(sc.max_gap, 0.5) << "trial " << trial;
    }
}

TEST(Assemble, SamplesKeepTheBestCandidate) {
    const auto s = scrambled_chair();
    const pipeline::PreparedKit k = pipeline::prepare_kit(s.kit, fast_options().kit);
    const io::PoseMatrix truth = truth_poses(s, k);
    io::PoseMatrix floating = truth;
    floating(5, 2) += 1.0f;
    FixedCandidates provider({floating, truth, floating});
    AssembleOptions o = fast_options();
    o.samples = 3;
    o.selection.rule = pipeline::SelectionRule::defects_only;
    const auto r = pipeline::assemble_kit(s.kit, provider, o);
    EXPECT_EQ(r.selected, 1);
    ASSERT_EQ(r.scores.size(), 3u);
    EXPECT_EQ(r.poses, truth);
    bool timed_selection = false;
    for (const auto& [stage, ms] : r.timings_ms) timed_selection |= stage == "selection";
    EXPECT_TRUE(timed_selection);
    // The default rule (symmetry) replaces a zero-noise candidate with a leg pushed sideways by
    // the symmetric truth, and keeps candidate 0 among equals.
    io::PoseMatrix sideways = truth;
    sideways(0, 0) += 0.3f;
    FixedCandidates lopsided({sideways, truth});
    AssembleOptions d = fast_options();
    d.samples = 2;
    EXPECT_EQ(pipeline::assemble_kit(s.kit, lopsided, d).selected, 1);
    FixedCandidates equal({truth, truth});
    EXPECT_EQ(pipeline::assemble_kit(s.kit, equal, d).selected, 0);
}

TEST(KnownPoses, ReadsAssemblyAndScrambleReports) {
    test::TempDir dir;
    io::AssemblyReport rep;
    rep.model = "m";
    rep.parts.push_back({"a", test::make_transform({0, 0, 1}, 0.5, {1, 2, 3}), 0});
    io::write_assembly_report(rep, (dir / "r.json").string());
    const auto from_report = pipeline::load_known_poses((dir / "r.json").string());
    EXPECT_EQ(from_report.name(), "poses:r.json");
    test::write_text(
        dir / "s.json",
        R"({"parts": [{"name": "a", "kit_to_assembled": [[1,0,0,1],[0,1,0,2],[0,0,1,3],[0,0,0,1]]}]})");
    EXPECT_NO_THROW(pipeline::load_known_poses((dir / "s.json").string()));
    test::write_text(dir / "bad.json",
                     R"({"parts": [{"name": "a", "kit_to_assembled": [[1,0,0]]}]})");
    try {
        pipeline::load_known_poses((dir / "bad.json").string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::format);
    }
    test::write_text(dir / "other.json", R"([1, 2])");
    EXPECT_THROW(pipeline::load_known_poses((dir / "other.json").string()), Error);
    try {
        pipeline::load_known_poses((dir / "missing.json").string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::input);
    }
}

TEST(RunAssembly, WritesModelThumbnailAndReportOrNothing) {
    test::TempDir dir;
    const auto s = scrambled_chair();
    io::export_scene(s.kit, (dir / "kit.glb").string());
    KnownPoseProvider provider = truth_provider(s);
    pipeline::AssembleJob job;
    job.kit = (dir / "kit.glb").string();
    job.output = (dir / "out.glb").string();
    job.thumbnail = (dir / "out.png").string();
    job.report = (dir / "out.json").string();
    job.options = fast_options();
    job.thumbnail_options.width = job.thumbnail_options.height = 64;
    const auto r = pipeline::run_assembly(job, provider);
    ASSERT_TRUE(std::filesystem::exists(job.output));
    ASSERT_TRUE(std::filesystem::exists(job.thumbnail));
    const io::AssemblyReport rep = io::read_assembly_report(job.report);
    EXPECT_EQ(rep.model, "truth");
    ASSERT_EQ(rep.parts.size(), 6u);
    EXPECT_EQ(rep.parts[0].name, "leg_0");
    std::vector<std::string> stages;
    for (const auto& [stage, ms] : rep.timings_ms) {
        stages.push_back(stage);
        EXPECT_GE(ms, 0.0);
    }
    EXPECT_EQ(stages, (std::vector<std::string>{"import", "frames", "sampling", "equivalence",
                                                "inference", "compose", "thumbnail", "export"}));
    const io::Scene back = io::import_scene(job.output);
    ASSERT_EQ(back.parts.size(), 6u);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(back.parts[i].name, r.assembled.parts[i].name);

    // A failing kit leaves no output behind.
    pipeline::AssembleJob bad = job;
    bad.kit = (dir / "missing.glb").string();
    bad.output = (dir / "bad.glb").string();
    bad.report = (dir / "bad.json").string();
    EXPECT_THROW(pipeline::run_assembly(bad, provider), Error);
    EXPECT_FALSE(std::filesystem::exists(bad.output));
    EXPECT_FALSE(std::filesystem::exists(bad.report));
}

TEST(RunAssembly, TheProcesssRendererDrawsEachThumbnailAsItsFirstAndRecoversFromFailures) {
    // The render thread keeps one renderer, opened (and warmed up with a triangle) while the
    // job's first stages run; its images must not depend on what it drew before. (No renderer
    // is opened on this thread: EGL contexts on two threads upset Mesa, assembly.cpp.)
    test::TempDir dir;
    const auto s = scrambled_chair();
    io::export_scene(s.kit, (dir / "kit.glb").string());
    KnownPoseProvider provider = truth_provider(s);
    pipeline::AssembleJob job;
    job.kit = (dir / "kit.glb").string();
    job.options = fast_options();
    auto run = [&](const std::string& name, int size) {
        job.output = (dir / (name + ".glb")).string();
        job.thumbnail = (dir / (name + ".png")).string();
        job.thumbnail_options.width = job.thumbnail_options.height = size;
        pipeline::run_assembly(job, provider);
        return io::read_png(job.thumbnail);
    };
    const io::Image first = run("first", 48);
    const io::Image other = run("other", 80);
    const io::Image again = run("again", 48);
    ASSERT_EQ(first.width, 48);
    ASSERT_EQ(other.width, 80);
    EXPECT_TRUE(first.pixels == again.pixels) << "a thumbnail depends on the one drawn before";
    std::size_t drawn = 0;  // the chair is in the picture, not only the warm-up's background
    for (std::size_t k = 3; k < first.pixels.size(); k += 4) drawn += first.pixels[k] == 255;
    EXPECT_GT(drawn, first.pixel_count() / 20);

    // An EGL device that does not exist: the thumbnail stage fails, nothing is written, and
    // the next job with the default device renders as before.
    pipeline::AssembleJob bad = job;
    bad.egl.device = 99;
    bad.output = (dir / "bad.glb").string();
    bad.thumbnail = (dir / "bad.png").string();
    try {
        pipeline::run_assembly(bad, provider);
        ADD_FAILURE() << "EGL device 99 rendered";
    } catch (const pipeline::StageError& e) {
        EXPECT_EQ(e.stage(), "thumbnail") << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(bad.output));
    EXPECT_FALSE(std::filesystem::exists(bad.thumbnail));
    EXPECT_TRUE(run("recovered", 48).pixels == first.pixels);
}

}  // namespace
}  // namespace partasm
