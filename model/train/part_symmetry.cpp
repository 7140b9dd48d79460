// Axis rotations of a canonical frame and the ones a part is symmetric under (part_symmetry.h).
#include "model/train/part_symmetry.h"

#include <array>
#include <mutex>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "io/dataset.h"
#include "model/train/chamfer.h"
#include "pipeline/geometry/axis_rotations.h"

namespace partasm::model {

torch::Tensor axis_rotations() {
    // pipeline::axis_rotations() as a tensor: every signed permutation matrix with determinant +1,
    // the identity first, in that list's order.
    const std::vector<Eigen::Matrix3d>& list = pipeline::axis_rotations();
    std::vector<float> values;
    values.reserve(list.size() * 9);
    for (const Eigen::Matrix3d& m : list)
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) values.push_back(float(m(r, c)));
    return torch::tensor(values, torch::kFloat32).reshape({kAxisRotationCount, 3, 3});
}

namespace {

using SymmetrySet = std::array<bool, kAxisRotationCount>;

// Symmetries of parts seen before, by a hash of (probe points, threshold): eval scores every
// noise sample and every in-process copy of a shape with the same parts, so most calls find
// them here. Bounded; cleared when full.
struct SymmetryCache {
    std::mutex mutex;
    std::unordered_map<std::uint64_t, SymmetrySet> sets;
    static constexpr std::size_t kMaxEntries = 1u << 18;
};

SymmetryCache& cache() {
    static SymmetryCache c;
    return c;
}

}  // namespace

torch::Tensor part_symmetries(const torch::Tensor& points, const torch::Tensor& mask,
                              double threshold, std::int64_t probe_points) {
    torch::NoGradGuard no_grad;
    const std::int64_t B = points.size(0), P = points.size(1), n = points.size(2);
    const std::int64_t k = probe_points > 0 && probe_points < n ? probe_points : n;
    const torch::Tensor pts =
        points.narrow(2, 0, k).to(torch::kCPU, torch::kFloat32).contiguous().reshape({B * P, k, 3});
    const torch::Tensor real = mask.to(torch::kCPU, torch::kBool).reshape({B * P}).contiguous();
    const bool* is_real = real.data_ptr<bool>();
    const float* data = pts.data_ptr<float>();
    const std::size_t row_bytes = static_cast<std::size_t>(k) * 3 * sizeof(float);

    // Key per real row; the rows not in the cache, each distinct key once.
    std::vector<std::uint64_t> keys(static_cast<std::size_t>(B * P), 0);
    std::vector<SymmetrySet> sets(keys.size());
    std::vector<std::int64_t> todo;
    std::unordered_map<std::uint64_t, std::size_t> todo_of_key;
    {
        std::lock_guard<std::mutex> lock(cache().mutex);
        for (std::int64_t r = 0; r < B * P; ++r) {
            if (!is_real[r]) continue;
            // The row's bytes, then the threshold's.
            const std::uint64_t key =
                io::fnv1a_64(
                    std::string_view(reinterpret_cast<const char*>(data + r * k * 3), row_bytes)) ^
                io::fnv1a_64(
                    std::string_view(reinterpret_cast<const char*>(&threshold), sizeof threshold)) *
                    0x9e3779b97f4a7c15ULL;
            keys[static_cast<std::size_t>(r)] = key;
            const auto hit = cache().sets.find(key);
            if (hit != cache().sets.end())
                sets[static_cast<std::size_t>(r)] = hit->second;
            else if (todo_of_key.emplace(key, todo.size()).second)
                todo.push_back(r);
        }
    }
    if (!todo.empty()) {
        const torch::Tensor rows = pts.index_select(0, torch::tensor(todo, torch::kInt64));
        const torch::Tensor rot = axis_rotations();
        std::vector<torch::Tensor> per_rotation;
        per_rotation.reserve(kAxisRotationCount);
        // One rotation at a time: chamfers of k x k for the rows to do, never 24 of them in
        // memory at once.
        for (std::int64_t g = 0; g < kAxisRotationCount; ++g) {
            const torch::Tensor rotated = torch::matmul(rows, rot[g].transpose(0, 1));  // g p
            per_rotation.push_back(chamfer_distance(rotated, rows) < threshold);
        }
        const torch::Tensor found = torch::stack(per_rotation, 1).contiguous();  // T x 24
        const bool* f = found.data_ptr<bool>();
        std::vector<SymmetrySet> computed(todo.size());
        for (std::size_t t = 0; t < todo.size(); ++t)
            for (std::int64_t g = 0; g < kAxisRotationCount; ++g)
                computed[t][static_cast<std::size_t>(g)] =
                    f[t * kAxisRotationCount + static_cast<std::size_t>(g)];
        std::lock_guard<std::mutex> lock(cache().mutex);
        if (cache().sets.size() + todo.size() > SymmetryCache::kMaxEntries) cache().sets.clear();
        for (std::size_t t = 0; t < todo.size(); ++t)
            cache().sets[keys[static_cast<std::size_t>(todo[t])]] = computed[t];
        for (std::int64_t r = 0; r < B * P; ++r) {
            if (!is_real[r]) continue;
            const auto it = todo_of_key.find(keys[static_cast<std::size_t>(r)]);
            if (it != todo_of_key.end()) sets[static_cast<std::size_t>(r)] = computed[it->second];
        }
    }
    torch::Tensor sym = torch::zeros({B * P, kAxisRotationCount}, torch::kBool);
    bool* out = sym.data_ptr<bool>();
    for (std::int64_t r = 0; r < B * P; ++r) {
        out[r * kAxisRotationCount] = true;  // the identity, padded slots too
        if (!is_real[r]) continue;
        for (std::int64_t g = 1; g < kAxisRotationCount; ++g)
            out[r * kAxisRotationCount + g] = sets[static_cast<std::size_t>(r)][std::size_t(g)];
    }
    return sym.reshape({B, P, kAxisRotationCount}).to(points.device());
}

}  // namespace partasm::model
