// The generator's random draws, part placement and shape assembly.
#include "pipeline/synth/shape_builder.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "io/error.h"
#include "pipeline/synth/validate.h"

namespace partasm::pipeline::synth {

int Rng::integer(int lo, int hi) {
    if (hi <= lo) return lo;
    const std::uint64_t span = static_cast<std::uint64_t>(hi - lo) + 1;
    return lo + static_cast<int>(next() % span);
}

int Rng::weighted(const std::vector<double>& weights) {
    double total = 0.0;
    for (double w : weights) total += w;
    double u = uniform(0.0, total);
    for (std::size_t i = 0; i < weights.size(); ++i) {
        if (u < weights[i]) return static_cast<int>(i);
        u -= weights[i];
    }
    return static_cast<int>(weights.size()) - 1;
}

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
    Rng r(a ^ (b * 0xD1B54A32D192ED03ull + 0x8CB92BA72F3D8DD7ull));
    r.next();
    return r.next();
}

Affine at(double x, double y, double z) {
    Affine a = Affine::Identity();
    a.translation() = Vec3(x, y, z);
    return a;
}

Affine at_rot_y(double x, double y, double z, double angle) {
    Affine a = at(x, y, z);
    a.linear() = Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix();
    return a;
}

Affine rot(const Vec3& axis, double angle) {
    Affine a = Affine::Identity();
    a.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    return a;
}

io::Mesh transformed(const io::Mesh& mesh, const Affine& a) {
    io::Mesh m = mesh;
    for (Eigen::Index i = 0; i < m.positions.rows(); ++i) {
        const Vec3 p = a * Vec3(mesh.positions.row(i).cast<double>().transpose());
        m.positions.row(i) = p.cast<float>().transpose();
    }
    if (a.linear().determinant() < 0.0) m.triangles.col(1).swap(m.triangles.col(2));
    return m;
}

double min_y(const io::Mesh& mesh, const Affine& a) {
    double y = 1e300;
    for (Eigen::Index i = 0; i < mesh.positions.rows(); ++i)
        y = std::min(y, (a * Vec3(mesh.positions.row(i).cast<double>().transpose())).y());
    return y;
}

int ShapeBuilder::material(const std::string& name, const Eigen::Vector4f& rgba, float metallic,
                           float roughness) {
    io::Material m;
    m.name = name;
    m.base_color = rgba;
    m.metallic = metallic;
    m.roughness = roughness;
    materials_.push_back(m);
    return static_cast<int>(materials_.size()) - 1;
}

int ShapeBuilder::add(const std::string& label, const std::string& path, const io::Mesh& mesh,
                      const Affine& placement, int material) {
    return add_copies(label, path, mesh, {placement}, material).front();
}

std::vector<int> ShapeBuilder::add_copies(const std::string& label, const std::string& path,
                                          const io::Mesh& mesh,
                                          const std::vector<Affine>& placements, int material) {
    return add_copies(std::vector<std::string>(placements.size(), label), path, mesh, placements,
                      material);
}

std::vector<int> ShapeBuilder::add_copies(const std::vector<std::string>& labels,
                                          const std::string& path, const io::Mesh& mesh,
                                          const std::vector<Affine>& placements, int material) {
    PARTASM_ASSERT(!placements.empty(), "add_copies: no placement");
    PARTASM_ASSERT(labels.size() == placements.size(), "add_copies: one label per placement");
    PARTASM_ASSERT(placements.size() <= 8, "add_copies: copy groups have at most 8 parts");
    // Centre the mesh on its bounding-box centre (in float, so that every copy shares the
    // very same arrays) and fold the offset into each transform.
    io::Mesh centred = mesh;
    const Eigen::RowVector3f lo = mesh.positions.colwise().minCoeff();
    const Eigen::RowVector3f hi = mesh.positions.colwise().maxCoeff();
    const Eigen::RowVector3f c = 0.5f * (lo + hi);
    centred.positions.rowwise() -= c;
    const Affine offset = at(c.x(), c.y(), c.z());
    std::vector<int> ids;
    const int group = groups_++;
    for (std::size_t k = 0; k < placements.size(); ++k) {
        parts_.push_back(
            {labels[k], path, centred, (placements[k] * offset).matrix(), material, group});
        ids.push_back(static_cast<int>(parts_.size()) - 1);
    }
    return ids;
}

bool sizes_look_alike(Vec3 a, Vec3 b, double threshold) {
    std::sort(a.data(), a.data() + 3, std::greater<>());
    std::sort(b.data(), b.data() + 3, std::greater<>());
    return (a - b).norm() < threshold * 0.5 * (a.norm() + b.norm());
}

bool ShapeBuilder::looks_like_a_part(const Vec3& size, double threshold) const {
    return std::any_of(parts_.begin(), parts_.end(), [&](const PartRec& r) {
        const Vec3 extents =
            (r.mesh.positions.colwise().maxCoeff() - r.mesh.positions.colwise().minCoeff())
                .cast<double>()
                .transpose();
        return sizes_look_alike(size, extents, threshold);
    });
}

void ShapeBuilder::contact(int a, int b) {
    PARTASM_ASSERT(a != b, "contact: a part cannot touch itself");
    contacts_.emplace_back(std::min(a, b), std::max(a, b));
}

void ShapeBuilder::contact_if_touching(int a, int b) {
    PARTASM_ASSERT(a != b, "contact: a part cannot touch itself");
    maybe_contacts_.emplace_back(std::min(a, b), std::max(a, b));
}

void ShapeBuilder::feature(const std::string& axis, const std::string& value) {
    for (auto& f : features_)
        if (f.first == axis) {
            f.second = value;
            return;
        }
    features_.emplace_back(axis, value);
}

SynthShape ShapeBuilder::finish(Category category, int index) {
    SynthShape s;
    s.category = category;
    s.index = index;
    char id[64];
    std::snprintf(id, sizeof id, "%s_%06d", to_string(category), index);
    s.id = id;

    double floor = 1e300;
    for (const PartRec& p : parts_) floor = std::min(floor, min_y(p.mesh, Affine(p.transform)));
    std::map<std::string, int> counters;
    for (const PartRec& p : parts_) {
        io::Part part;
        part.name = p.label + "_" + std::to_string(counters[p.label]++);
        part.label = p.label;
        part.mesh = p.mesh;
        part.transform = p.transform;
        part.transform(1, 3) -= floor;
        part.source = "synth:" + s.id;
        part.set_material(p.material);
        s.scene.parts.push_back(std::move(part));
        s.semantic_path.push_back(p.path + "/" + p.label);
    }
    // Dense group ids in order of first appearance.
    std::map<int, int> dense;
    for (const PartRec& p : parts_) {
        auto it = dense.find(p.group);
        if (it == dense.end()) it = dense.emplace(p.group, static_cast<int>(dense.size())).first;
        s.copy_group.push_back(it->second);
    }
    for (const auto& [a, b] : maybe_contacts_)
        if (parts_within(s.scene.parts[static_cast<std::size_t>(a)],
                         s.scene.parts[static_cast<std::size_t>(b)], 1e-3))
            contacts_.emplace_back(a, b);
    std::sort(contacts_.begin(), contacts_.end());
    contacts_.erase(std::unique(contacts_.begin(), contacts_.end()), contacts_.end());
    s.contacts = contacts_;
    s.scene.materials = materials_;
    s.scene.source = "synth:" + s.id;
    s.scene.format = "synth";
    s.scene.up_axis = io::UpAxis::y;
    s.scene.unit_scale = 1.0;

    for (const VariantAxis& axis : variant_axes(category)) {
        std::string value = "none";
        for (const auto& f : features_)
            if (f.first == axis.name) value = f.second;
        s.features.emplace_back(axis.name, value);
        if (!s.variant.empty()) s.variant += "/";
        s.variant += value;
    }
    return s;
}

double keep_apart(double x, double ref, double gap, Rng& rng, int up) {
    if (std::abs(x - ref) >= gap * 0.5 * (x + ref)) return x;
    const double extra = rng.uniform(0.02, 0.1);
    const bool go_up = up > 0 || (up == 0 && rng.chance(0.5));
    // |x' - ref| / mean(x', ref) >= gap for x' = ref (1 + f) or ref (1 - g):
    return go_up ? ref * (1.0 + gap / (1.0 - 0.5 * gap) + extra)
                 : ref * (1.0 - gap / (1.0 + 0.5 * gap) - extra);
}

int pick_feature(ShapeBuilder& b, Rng& rng, const std::string& axis,
                 const std::vector<double>& weights, const std::vector<std::string>& names) {
    PARTASM_ASSERT(weights.size() == names.size(), "pick_feature: one name per weight");
    const int k = rng.weighted(weights);
    b.feature(axis, names[static_cast<std::size_t>(k)]);
    return k;
}

Palette make_palette(ShapeBuilder& b, Rng& rng) {
    static const std::vector<Eigen::Vector4f> woods{
        {0.55f, 0.36f, 0.20f, 1.0f}, {0.72f, 0.53f, 0.34f, 1.0f}, {0.35f, 0.22f, 0.13f, 1.0f},
        {0.85f, 0.72f, 0.52f, 1.0f}, {0.92f, 0.92f, 0.90f, 1.0f}, {0.15f, 0.15f, 0.16f, 1.0f}};
    static const std::vector<Eigen::Vector4f> fabrics{
        {0.20f, 0.28f, 0.45f, 1.0f}, {0.55f, 0.15f, 0.12f, 1.0f}, {0.30f, 0.42f, 0.30f, 1.0f},
        {0.75f, 0.72f, 0.66f, 1.0f}, {0.25f, 0.25f, 0.27f, 1.0f}, {0.80f, 0.62f, 0.25f, 1.0f}};
    static const std::vector<Eigen::Vector4f> metals{
        {0.80f, 0.80f, 0.82f, 1.0f}, {0.10f, 0.10f, 0.11f, 1.0f}, {0.78f, 0.62f, 0.35f, 1.0f}};
    Palette p;
    p.wood = b.material("wood", rng.pick(woods), 0.0f, 0.7f);
    p.wood2 = b.material("wood_accent", rng.pick(woods), 0.0f, 0.6f);
    p.metal = b.material("metal", rng.pick(metals), 1.0f, 0.35f);
    p.fabric = b.material("fabric", rng.pick(fabrics), 0.0f, 0.95f);
    p.fabric2 = b.material("fabric_accent", rng.pick(fabrics), 0.0f, 0.95f);
    p.light = b.material("light", {1.0f, 0.95f, 0.80f, 1.0f}, 0.0f, 0.3f);
    return p;
}

int segments(Rng& rng, int lo, int hi, int multiple) {
    const int a = (lo + multiple - 1) / multiple, z = hi / multiple;
    return multiple * rng.integer(a, std::max(a, z));
}

/// A handle on a front face whose outward normal is +Z, mesh with its contact face at z = 0.
io::Mesh make_handle(Rng& rng, bool* is_knob) {
    constexpr double kPi = 3.14159265358979323846;
    *is_knob = rng.chance(0.5);
    if (*is_knob) {
        const double rk = rng.uniform(0.01, 0.018), l = rng.uniform(0.02, 0.035);
        const io::Mesh knob = make_lathe_solid(
            {{0, 0}, {0.5 * rk, 0}, {0.5 * rk, 0.45 * l}, {rk, 0.7 * l}, {0.8 * rk, l}, {0, l}},
            segments(rng, 8, 20, 4));
        return transformed(knob, rot(Vec3::UnitX(), 0.5 * kPi));
    }
    const double len = rng.uniform(0.08, 0.16), off = rng.uniform(0.025, 0.04),
                 r = rng.uniform(0.005, 0.008);
    std::vector<Vec3> path{
        {-0.5 * len, 0, 0}, {-0.5 * len, 0, off}, {0.5 * len, 0, off}, {0.5 * len, 0, 0}};
    return make_swept_tube(round_corners(path, 0.4 * off, 4), Vec3::UnitY(), r,
                           segments(rng, 8, 12, 4));
}

std::vector<int> add_leg_frame(ShapeBuilder& b, const std::string& label, const std::string& path,
                               const io::Mesh& bar, const Vec3& corner,
                               const std::vector<int>& legs, int material) {
    constexpr double kPi = 3.14159265358979323846;
    const double x = corner.x(), y = corner.y(), z = corner.z();
    const auto s = b.add_copies(
        label, path, bar,
        {at(0, y, z), at(0, y, -z), at_rot_y(x, y, 0, 0.5 * kPi), at_rot_y(-x, y, 0, 0.5 * kPi)},
        material);
    b.contact(s[0], legs[0]), b.contact(s[0], legs[1]);
    b.contact(s[1], legs[2]), b.contact(s[1], legs[3]);
    b.contact(s[2], legs[0]), b.contact(s[2], legs[3]);
    b.contact(s[3], legs[1]), b.contact(s[3], legs[2]);
    return s;
}

}  // namespace partasm::pipeline::synth
