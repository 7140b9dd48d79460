// Internals shared by the category generators of pipeline/synth: a portable seeded RNG and a
// builder that turns meshes + placements into a SynthShape with names, copy groups,
// hierarchy and contacts.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/random.h"
#include "pipeline/synth/primitives.h"
#include "pipeline/synth/synth.h"

namespace partasm::pipeline::synth {

/// The synth generator: pipeline::Random's SplitMix64 stream with the draws furniture needs. Its
/// outputs are defined by this code alone (no std::uniform_*_distribution, whose results differ
/// between standard libraries).
class Rng : public Random {
public:
    explicit Rng(std::uint64_t seed) : Random(seed) {}
    /// Uniform integer in [lo, hi] (inclusive).
    int integer(int lo, int hi);
    bool chance(double p) { return uniform(0.0, 1.0) < p; }
    /// Index drawn with the given (unnormalized) weights.
    int weighted(const std::vector<double>& weights);
    template <class T>
    const T& pick(const std::vector<T>& values) {
        return values[static_cast<std::size_t>(integer(0, static_cast<int>(values.size()) - 1))];
    }
};

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b);

using Affine = Eigen::Affine3d;

/// Translation.
Affine at(double x, double y, double z);
/// Rotation about +Y by `angle` radians, then translation.
Affine at_rot_y(double x, double y, double z, double angle);
/// Rotation about an axis through the origin.
Affine rot(const Vec3& axis, double angle);

/// Applies an affine map to a mesh's vertices (construction-frame convenience; the result is
/// re-oriented if the map reflects).
io::Mesh transformed(const io::Mesh& mesh, const Affine& a);

/// Lowest / highest y of a mesh after an affine map.
double min_y(const io::Mesh& mesh, const Affine& a);

class ShapeBuilder {
public:
    explicit ShapeBuilder(std::string root) : root_(std::move(root)) {}

    /// Adds a material; returns its index.
    int material(const std::string& name, const Eigen::Vector4f& rgba, float metallic,
                 float roughness);

    /// Adds one part. `mesh` is in a construction frame; the part's world vertices are
    /// placement * p. `path` is the semantic path of its parent group ("chair/chair_base").
    int add(const std::string& label, const std::string& path, const io::Mesh& mesh,
            const Affine& placement, int material);
    /// Adds exact copies of one mesh, one per placement (one copy group when >= 2).
    std::vector<int> add_copies(const std::string& label, const std::string& path,
                                const io::Mesh& mesh, const std::vector<Affine>& placements,
                                int material);

    /// Exact copies of one mesh whose parts carry different labels (a bookcase's bottom panel
    /// and shelves cut from one board): labels[k] goes with placements[k].
    std::vector<int> add_copies(const std::vector<std::string>& labels, const std::string& path,
                                const io::Mesh& mesh, const std::vector<Affine>& placements,
                                int material);

    void contact(int a, int b);
    void contact(const std::vector<int>& a, int b) {
        for (int i : a) contact(i, b);
    }
    /// A contact that depends on rounded or tessellated detail: kept by finish() only when
    /// the parts come within 1 mm (part_distance in validate.h).
    void contact_if_touching(int a, int b);
    void contact_if_touching(const std::vector<int>& a, int b) {
        for (int i : a) contact_if_touching(i, b);
    }
    void feature(const std::string& axis, const std::string& value);
    int part_count() const { return static_cast<int>(parts_.size()); }
    /// Whether a box of `size` would pass for a copy of a part already added (sizes_look_alike
    /// against each part's bounding box in its construction frame): a generator's check before it
    /// adds a board that must not look like a copy (generate_shape checks the finished shape's
    /// canonical frames).
    bool looks_like_a_part(const Vec3& size, double threshold) const;

    /// Finishes: names parts `<label>_<k>`, moves the lowest point to y = 0, fills features of
    /// every axis of the category ("none" when not set).
    SynthShape finish(Category category, int index);

private:
    struct PartRec {
        std::string label, path;
        io::Mesh mesh;  // centred
        Eigen::Matrix4d transform;
        int material;
        int group;
    };
    std::string root_;
    std::vector<PartRec> parts_;
    std::vector<io::Material> materials_;
    std::vector<std::pair<int, int>> contacts_, maybe_contacts_;
    std::vector<std::pair<std::string, std::string>> features_;
    int groups_ = 0;
};

/// Whether two boxes would pass for copies of each other to the geometry stage: their sizes (any
/// order of the axes) within `threshold` as pipeline/geometry/equivalence.h compares canonical
/// extents.
bool sizes_look_alike(Vec3 a, Vec3 b, double threshold);

/// x when it differs from `ref` by at least `gap` (a fraction of their mean), else ref moved
/// by (1 + gap + a little) up or down (random side; `up` = 1 forces up, -1 down). Keeps parts
/// that are not copies apart in size, so that the geometry stage does not take them for copies.
double keep_apart(double x, double ref, double gap, Rng& rng, int up = 0);

/// Draws one of `names` with the given (unnormalized) weights (Rng::weighted), records it as
/// the value of feature `axis` and returns its index.
int pick_feature(ShapeBuilder& b, Rng& rng, const std::string& axis,
                 const std::vector<double>& weights, const std::vector<std::string>& names);

/// A furniture palette: a few materials per shape.
struct Palette {
    int wood = -1, wood2 = -1, metal = -1, fabric = -1, fabric2 = -1, light = -1;
};
Palette make_palette(ShapeBuilder& b, Rng& rng);

/// An angular tessellation count: a multiple of `multiple` in [lo, hi].
int segments(Rng& rng, int lo, int hi, int multiple);

/// A drawer/door handle (knob or bar pull) whose contact face lies in z = 0, protruding
/// toward +Z; bars run along X.
io::Mesh make_handle(Rng& rng, bool* is_knob);

/// Four exact copies of `bar` (a bar along X, centred) framing four legs that stand at (x, z),
/// (-x, z), (-x, -z), (x, -z) (`legs`, in that order), at height y of `corner` = (x, y, z): along
/// the front (z) and the back (-z), then turned about +Y along the sides at x and -x. Each bar
/// touches the two legs at its ends. Returns the bars in that order (aprons, box stretchers).
std::vector<int> add_leg_frame(ShapeBuilder& b, const std::string& label, const std::string& path,
                               const io::Mesh& bar, const Vec3& corner,
                               const std::vector<int>& legs, int material);

/// Category generators (chair.cpp, table.cpp, ...); each returns a finished shape.
SynthShape generate_chair(Rng& rng, int index);
SynthShape generate_table(Rng& rng, int index);
SynthShape generate_lamp(Rng& rng, int index);
SynthShape generate_storage(Rng& rng, int index);
SynthShape generate_bed(Rng& rng, int index);
SynthShape generate_sofa(Rng& rng, int index);

}  // namespace partasm::pipeline::synth
