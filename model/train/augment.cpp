// Label-preserving augmentations of training shapes (model/train/augment.h).
#include "model/train/augment.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <map>

namespace partasm::model {
namespace {

// Uniform in [0, 1) from the top 53 bits (std::uniform_real_distribution is implementation-defined).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Standard normal by Box-Muller (std::normal_distribution is implementation-defined).
double normal(std::mt19937_64& rng) {
    const double u1 = std::max(uniform01(rng), 1e-300), u2 = uniform01(rng);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

io::ShapeRecord augment_shape(const io::ShapeRecord& record, const AugmentOptions& o, std::mt19937_64& rng) {
    io::ShapeRecord r = record;
    const std::size_t P = r.part_count();
    // Per-part linear map of the canonical frame: L = F * S (flip after scale; both diagonal).
    std::vector<Eigen::Vector3f> diag(P, Eigen::Vector3f::Ones());
    if (o.scale > 0) {
        std::map<std::int32_t, Eigen::Vector3f> per_class;
        for (std::size_t i = 0; i < P; ++i) {
            const std::int32_t c = i < r.equivalence.size() ? r.equivalence[i] : static_cast<std::int32_t>(i);
            auto it = per_class.find(c);
            if (it == per_class.end()) {
                Eigen::Vector3f s;
                for (int a = 0; a < 3; ++a) s[a] = static_cast<float>(1.0 + o.scale * (2.0 * uniform01(rng) - 1.0));
                it = per_class.emplace(c, s).first;
            }
            diag[i] = it->second;
        }
    }
    std::vector<Eigen::Vector3f> flip(P, Eigen::Vector3f::Ones());
    if (o.flip > 0)
        for (std::size_t i = 0; i < P; ++i) {
            if (uniform01(rng) >= o.flip) continue;
            const int keep = static_cast<int>(rng() % 3);  // the axis whose sign stays
            for (int a = 0; a < 3; ++a) flip[i][a] = a == keep ? 1.0f : -1.0f;
        }
    for (std::size_t i = 0; i < P; ++i) {
        const Eigen::Vector3f L = flip[i].cwiseProduct(diag[i]);
        if (L != Eigen::Vector3f::Ones()) {
            r.points[i] = (r.points[i].array().rowwise() * L.transpose().array()).matrix();
            for (std::size_t j = 0; j < P; ++j) {
                const Eigen::Index row = r.contact_row(i, j);
                if (r.contacts(row, 0) != 0)
                    r.contacts.row(row).tail<3>() = r.contacts.row(row).tail<3>().cwiseProduct(L.transpose());
            }
        }
        if (flip[i] != Eigen::Vector3f::Ones()) {
            Eigen::Quaternionf q(r.poses(i, 3), r.poses(i, 4), r.poses(i, 5), r.poses(i, 6));
            const Eigen::Matrix3f R = q.normalized().toRotationMatrix() * flip[i].asDiagonal();
            Eigen::Quaternionf q2(R);
            q2.normalize();
            if (q2.w() < 0) q2.coeffs() = -q2.coeffs();
            r.poses(i, 3) = q2.w();
            r.poses(i, 4) = q2.x();
            r.poses(i, 5) = q2.y();
            r.poses(i, 6) = q2.z();
            if (i < r.normals.size())
                r.normals[i] = (r.normals[i].array().rowwise() * flip[i].transpose().array()).matrix();
        }
    }
    if (o.scale > 0) r.normals.clear();
    if (o.noise > 0)
        for (io::PointMatrix& m : r.points)
            for (Eigen::Index k = 0; k < m.rows(); ++k)
                for (int a = 0; a < 3; ++a) m(k, a) += static_cast<float>(o.noise * normal(rng));
    return r;
}

}  // namespace partasm::model
