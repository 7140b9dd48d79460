// Packing shape records into padded batch tensors and network inputs.
#include <fmt/format.h>

#include "io/error.h"
#include "model/train/batch.h"
#include "model/train/networks.h"

namespace partasm::model {

Batch Batch::to(const torch::Device& device) const {
    return {points.to(device), poses.to(device), equivalence.to(device),
            slots.to(device),  mask.to(device),  contacts.to(device)};
}

Batch Batch::slice(std::int64_t begin, std::int64_t end) const {
    return {points.slice(0, begin, end),      poses.slice(0, begin, end),
            equivalence.slice(0, begin, end), slots.slice(0, begin, end),
            mask.slice(0, begin, end),        contacts.slice(0, begin, end)};
}

Batch Batch::repeat(std::int64_t times) const {
    auto rep = [&](const torch::Tensor& t) {
        std::vector<std::int64_t> r(t.dim(), 1);
        r[0] = times;
        return t.repeat(r);
    };
    return {rep(points), rep(poses), rep(equivalence), rep(slots), rep(mask), rep(contacts)};
}

Batch make_batch(const std::vector<const io::ShapeRecord*>& records, int points, int max_parts) {
    const auto B = static_cast<std::int64_t>(records.size());
    std::int64_t P = 1;
    for (const io::ShapeRecord* r : records) {
        const auto parts = static_cast<std::int64_t>(r->part_count());
        if (parts > max_parts)
            throw Error(ErrorKind::format, fmt::format("{}: {} parts, the model takes at most {}",
                                                       r->shape_id, parts, max_parts));
        if (parts == 0) throw Error(ErrorKind::format, fmt::format("{}: no parts", r->shape_id));
        if (static_cast<int>(r->points_per_part()) < points)
            throw Error(ErrorKind::format, fmt::format("{}: {} points per part, the model needs {}",
                                                       r->shape_id, r->points_per_part(), points));
        P = std::max(P, parts);
    }
    const std::int64_t n = points;
    Batch b;
    b.points = torch::zeros({B, P, n, 3});
    b.poses = torch::zeros({B, P, 7});
    b.poses.select(2, 3).fill_(1.0f);
    b.equivalence = torch::full({B, P}, -1, torch::kInt64);
    b.slots = torch::arange(P, torch::kInt64).unsqueeze(0).repeat({B, 1});
    b.mask = torch::zeros({B, P}, torch::kBool);
    b.contacts = torch::zeros({B, P, P, 4});
    auto pts = b.points.accessor<float, 4>();
    auto pose = b.poses.accessor<float, 3>();
    auto eq = b.equivalence.accessor<std::int64_t, 2>();
    auto mask = b.mask.accessor<bool, 2>();
    auto con = b.contacts.accessor<float, 4>();
    for (std::int64_t s = 0; s < B; ++s) {
        const io::ShapeRecord& r = *records[s];
        const auto parts = static_cast<std::int64_t>(r.part_count());
        if (static_cast<std::int64_t>(r.points.size()) != parts || r.poses.rows() != parts ||
            static_cast<std::int64_t>(r.equivalence.size()) != parts ||
            r.contacts.rows() != parts * parts)
            throw Error(ErrorKind::format,
                        fmt::format("{}: inconsistent record sizes", r.shape_id));
        for (std::int64_t i = 0; i < parts; ++i) {
            mask[s][i] = true;
            eq[s][i] = std::min<std::int64_t>(r.equivalence[i], max_parts - 1);
            for (int k = 0; k < 7; ++k) pose[s][i][k] = r.poses(i, k);
            const io::PointMatrix& cloud = r.points[i];
            for (std::int64_t p = 0; p < n; ++p)
                for (int k = 0; k < 3; ++k) pts[s][i][p][k] = cloud(p, k);
            for (std::int64_t j = 0; j < parts; ++j)
                for (int k = 0; k < 4; ++k) con[s][i][j][k] = r.contacts(i * parts + j, k);
        }
    }
    return b;
}

NetInput make_input(const Batch& batch, const ModelConfig& config, const torch::Tensor& noise,
                    std::int64_t samples) {
    NetInput in;
    in.points = batch.points;
    in.mask = batch.mask;
    in.samples = samples;
    in.encoding = instance_encoding(batch.slots, batch.equivalence, batch.mask, config.encoding,
                                    config.max_parts);
    if (noise.defined()) {
        in.noise = noise;
    } else {
        PARTASM_ASSERT(samples == 1 || config.noise_dim == 0,
                       "make_input: several samples need noise");
        in.noise = torch::zeros({samples * batch.size(), batch.slot_count(), config.noise_dim},
                                batch.points.options());
    }
    PARTASM_ASSERT(in.noise.size(0) == samples * batch.size() &&
                       in.noise.size(1) == batch.slot_count() &&
                       in.noise.size(2) == config.noise_dim,
                   "make_input: noise must be (S * B) x P x noise_dim");
    return in;
}

torch::Tensor repeat_samples(const torch::Tensor& t, std::int64_t samples) {
    if (samples == 1) return t;
    std::vector<std::int64_t> r(t.dim(), 1);
    r[0] = samples;
    return t.repeat(r);
}

}  // namespace partasm::model
