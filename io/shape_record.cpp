// Checks of a ShapeRecord's shapes and values, and reordering its parts.
#include "io/shape_record.h"

#include <cmath>
#include <map>

#include "io/error.h"

namespace partasm::io {

void validate_shape_record(const ShapeRecord& r) {
    const auto fail = [&](const std::string& what) {
        throw Error(ErrorKind::format, (r.shape_id.empty() ? "<no id>" : r.shape_id) + ": " + what);
    };
    const std::size_t p = r.part_count();
    if (r.shape_id.empty()) fail("empty shape id");
    if (p == 0) fail("no parts");
    if (r.part_labels.size() != p)
        fail("part_labels has " + std::to_string(r.part_labels.size()) + " entries for " +
             std::to_string(p) + " parts");
    if (r.points.size() != p) fail("points has " + std::to_string(r.points.size()) + " clouds");
    if (!r.normals.empty() && r.normals.size() != p) fail("normals do not match the parts");
    const Eigen::Index n = r.points.front().rows();
    if (n == 0) fail("zero points per part");
    for (std::size_t i = 0; i < p; ++i) {
        if (r.points[i].rows() != n)
            fail("part " + std::to_string(i) + " has a different point count");
        if (!r.normals.empty() && r.normals[i].rows() != n)
            fail("normals of part " + std::to_string(i) + " do not match its points");
        if (!r.points[i].allFinite()) fail("part " + std::to_string(i) + " has non-finite points");
    }
    if (static_cast<std::size_t>(r.poses.rows()) != p) fail("poses is not P x 7");
    if (r.equivalence.size() != p) fail("equivalence is not P");
    if (static_cast<std::size_t>(r.contacts.rows()) != p * p) fail("contacts is not (P*P) x 4");
    if (!r.poses.allFinite() || !r.contacts.allFinite()) fail("non-finite pose or contact");
    if (!(r.scale > 0.0) || !std::isfinite(r.scale)) fail("scale is not positive");
}

ShapeRecord permute_parts(const ShapeRecord& r, const std::vector<std::size_t>& order) {
    const std::size_t P = r.part_count();
    std::vector<char> seen(P, 0);
    bool ok = order.size() == P;
    for (std::size_t k = 0; ok && k < P; ++k) ok = order[k] < P && !seen[order[k]]++;
    if (!ok)
        throw Error(ErrorKind::usage,
                    r.shape_id + ": permute_parts: not a permutation of the parts");
    ShapeRecord out = r;
    out.contacts = ContactMatrix::Zero(r.contacts.rows(), r.contacts.cols());
    std::map<std::int32_t, std::int32_t> renumber;
    for (std::size_t k = 0; k < P; ++k) {
        const std::size_t i = order[k];
        out.part_names[k] = r.part_names[i];
        if (i < r.part_labels.size() && k < out.part_labels.size())
            out.part_labels[k] = r.part_labels[i];
        out.points[k] = r.points[i];
        if (r.normals.size() == P) out.normals[k] = r.normals[i];
        out.poses.row(Eigen::Index(k)) = r.poses.row(Eigen::Index(i));
        if (r.equivalence.size() == P) {
            const std::int32_t e = r.equivalence[i];
            out.equivalence[k] =
                e < 0 ? e : renumber.emplace(e, std::int32_t(renumber.size())).first->second;
        }
        if (std::size_t(r.contacts.rows()) == P * P)
            for (std::size_t l = 0; l < P; ++l)
                out.contacts.row(out.contact_row(k, l)) =
                    r.contacts.row(r.contact_row(i, order[l]));
    }
    return out;
}

}  // namespace partasm::io
