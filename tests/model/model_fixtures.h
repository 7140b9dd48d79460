// Small synthetic shapes and datasets for the model tests (no torch in this header).
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/sha256.h"
#include "io/shape_record.h"
#include "model/train/train.h"

namespace partasm::test {

/// Random points inside an axis-aligned box of full extents `size`, centred at 0 (an
/// asymmetric cloud: its rotation Chamfer has one clear minimum).
inline io::PointMatrix box_points(const Eigen::Vector3f& size, int n, std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    io::PointMatrix p(n, 3);
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3f x(u(rng), u(rng), u(rng));
        p.row(i) = x.cwiseProduct(size).transpose();
    }
    return p;
}

/// A shape of `parts` box parts with distinct sizes, except that parts 0 and 1 are identical
/// (one equivalence class) when `twins`; random poses (translation in [-0.6, 0.6]^3, a
/// rotation of at most `max_angle` radians about a random axis); contacts between consecutive
/// parts.
inline io::ShapeRecord make_shape(const std::string& id, int parts, int points, unsigned seed,
                                  bool twins = true, const std::string& split = "train",
                                  float max_angle = 3.14159265f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> size(0.15f, 0.8f), pos(-0.6f, 0.6f), unit(-1.0f, 1.0f);
    io::ShapeRecord r;
    r.shape_id = id;
    r.category = "test";
    r.split = split;
    r.poses = io::PoseMatrix::Zero(parts, 7);
    r.contacts = io::ContactMatrix::Zero(parts * parts, 4);
    Eigen::Vector3f twin_size(size(rng), size(rng), size(rng));
    std::int32_t next_class = 0;
    for (int i = 0; i < parts; ++i) {
        r.part_names.push_back("p" + std::to_string(i));
        r.part_labels.push_back("");
        const bool twin = twins && i < 2;
        const Eigen::Vector3f s =
            twin ? twin_size : Eigen::Vector3f(size(rng), size(rng), size(rng));
        // Equivalent parts share one point sample, as copies of one mesh sampled alike would.
        r.points.push_back(twin && i == 1 ? r.points[0] : box_points(s, points, rng));
        r.equivalence.push_back(twin && i == 1 ? 0 : next_class++);
        const Eigen::Vector3f axis = Eigen::Vector3f(unit(rng), unit(rng), unit(rng)).normalized();
        const float angle = max_angle * 0.5f * (unit(rng) + 1.0f);
        const Eigen::Quaternionf q(Eigen::AngleAxisf(angle, axis));
        r.poses.row(i) << pos(rng), pos(rng), pos(rng), q.w(), q.x(), q.y(), q.z();
    }
    // Consecutive parts touch at the midpoint X of their centres: c_ij = T_i^-1(X), so that the
    // ground-truth poses bring both contact points together.
    auto to_part = [&](int i, const Eigen::Vector3f& x) -> Eigen::Vector3f {
        const Eigen::Quaternionf q(r.poses(i, 3), r.poses(i, 4), r.poses(i, 5), r.poses(i, 6));
        return q.conjugate() * (x - Eigen::Vector3f(r.poses(i, 0), r.poses(i, 1), r.poses(i, 2)));
    };
    for (int i = 0; i + 1 < parts; ++i) {
        const Eigen::Vector3f x =
            0.5f * (r.poses.row(i).head<3>() + r.poses.row(i + 1).head<3>()).transpose();
        const Eigen::Vector3f a = to_part(i, x), b = to_part(i + 1, x);
        r.contacts.row(r.contact_row(i, i + 1)) << 1.0f, a.x(), a.y(), a.z();
        r.contacts.row(r.contact_row(i + 1, i)) << 1.0f, b.x(), b.y(), b.z();
    }
    return r;
}

// A table: a top (2 x 0.1 x 1) over two legs (0.1 x 1 x 0.1, one class) 1.8 apart along x, every
// canonical frame aligned with the object's; `top_x` scales the top's length.
inline io::ShapeRecord little_table(const std::string& id, float top_x) {
    io::ShapeRecord r = make_shape(id, 3, 64, 5, /*twins=*/true);
    std::mt19937 rng(9);
    r.points[0] = box_points(Eigen::Vector3f(2.0f * top_x, 0.1f, 1.0f), 64, rng);
    r.points[1] = box_points(Eigen::Vector3f(0.1f, 1.0f, 0.1f), 64, rng);
    r.points[2] = r.points[1];
    r.equivalence = {0, 1, 1};
    r.poses.row(0) << 0, 1, 0, 1, 0, 0, 0;
    r.poses.row(1) << 0.9f, 0.5f, 0, 1, 0, 0, 0;
    r.poses.row(2) << -0.9f, 0.5f, 0, 1, 0, 0, 0;
    return r;
}

/// Pointers to the records, as predict() and TemplateLibrary::build take them.
inline std::vector<const io::ShapeRecord*> record_pointers(const std::vector<io::ShapeRecord>& v) {
    std::vector<const io::ShapeRecord*> p;
    for (const io::ShapeRecord& r : v) p.push_back(&r);
    return p;
}

/// Three shapes of 4, 5 and 3 parts, 64 points each (parts 0 and 1 of each are twins): a small
/// template library for the retrieval tests.
inline std::vector<io::ShapeRecord> three_template_shapes() {
    return {make_shape("a", 4, 64, 1), make_shape("b", 5, 64, 2), make_shape("c", 3, 64, 3)};
}

/// The same three shapes with these categories (a, b, c), for the tests of categories.
inline std::vector<io::ShapeRecord> three_template_shapes(const std::string& a,
                                                          const std::string& b,
                                                          const std::string& c) {
    std::vector<io::ShapeRecord> shapes = three_template_shapes();
    shapes[0].category = a;
    shapes[1].category = b;
    shapes[2].category = c;
    return shapes;
}

/// Writes the records as a one-shard HDF5 dataset under `dir` (manifest.json + shard-00000.h5).
inline void write_dataset(const std::filesystem::path& dir,
                          const std::vector<io::ShapeRecord>& records) {
    std::filesystem::create_directories(dir);
    const std::string shard = io::shard_name(0, io::DatasetFormat::hdf5);
    io::write_hdf5_shard((dir / shard).string(), records, 0);
    io::Manifest m;
    io::ManifestShard s;
    s.index = 0;
    s.name = shard;
    s.files = {shard};
    s.shape_count = records.size();
    s.sha256 = io::sha256_files({(dir / shard).string()});
    m.shards.push_back(s);
    for (std::size_t i = 0; i < records.size(); ++i) {
        io::ManifestShape sh;
        sh.id = records[i].shape_id;
        sh.category = records[i].category;
        sh.split = records[i].split;
        sh.shard = 0;
        sh.slot = i;
        sh.part_count = records[i].part_count();
        m.shapes.push_back(sh);
    }
    m.input_count = records.size();
    io::write_manifest((dir / "manifest.json").string(), m);
}

/// A tiny, fast training configuration for tests (2 layers of width 32, 32 points, 8 slots,
/// 2 noise samples, 3 epochs at a constant lr of 1e-3, seed 5, no progress bar).
inline model::TrainOptions tiny_train_options(const std::filesystem::path& data,
                                              const std::filesystem::path& out) {
    model::TrainOptions o;
    o.data = {{data.string(), 1}};
    o.out = out.string();
    o.model.layers = 2;
    o.model.d_model = 32;
    o.model.heads = 2;
    o.model.ff_dim = 64;
    o.model.points = 32;
    o.model.noise_dim = 4;
    o.model.max_parts = 8;
    o.model.decoder_layers = 1;
    o.batch_size = 2;
    o.samples = 2;
    o.epochs = 3;
    o.lr = 1e-3;
    o.lr_schedule = "constant";
    o.progress = "off";
    o.seed = 5;
    return o;
}

}  // namespace partasm::test
