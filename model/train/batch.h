// Batches of shapes as padded libtorch tensors, and the network input built from them.
// Tensor conventions (REFERENCE.md):
//   B shapes, P part slots (padded; P <= max_parts), n points per part, S noise samples.
//   pose rows [tx, ty, tz, qw, qx, qy, qz]: canonical part frame -> normalized object space,
//   x = R(q) c + t.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "io/shape_record.h"
#include "model/engine/model_config.h"

namespace partasm::model {

/// A batch of shapes as dense padded tensors (padded slots are zero, mask false).
struct Batch {
    torch::Tensor points;       ///< B x P x n x 3 float, part canonical frame
    torch::Tensor poses;        ///< B x P x 7 float, ground truth (identity in padded slots)
    torch::Tensor equivalence;  ///< B x P int64 equivalence class (0-based), -1 padded
    torch::Tensor slots;        ///< B x P int64 inter-class slot of each part (its input index)
    torch::Tensor mask;         ///< B x P bool, true for real parts
    torch::Tensor contacts;     ///< B x P x P x 4 float [flag, x, y, z] (ShapeRecord::contacts)

    std::int64_t size() const { return points.size(0); }
    std::int64_t slot_count() const { return points.size(1); }
    Batch to(const torch::Device& device) const;
    /// Rows [begin, end) of every tensor.
    Batch slice(std::int64_t begin, std::int64_t end) const;
    /// Each shape repeated `times` times, sample-major: row s * B + b is shape b.
    Batch repeat(std::int64_t times) const;
};

/// Packs records into a batch with P = the largest part count among them, keeping the first
/// `points` points of every part (the dataset stores them in sampling order, so a prefix is a
/// uniform subset). Throws Error(format) "<shape id>: ..." when a record has fewer points or more
/// than `max_parts` parts.
Batch make_batch(const std::vector<const io::ShapeRecord*>& records, int points, int max_parts);

/// What every assembly network reads. The part features do not depend on the noise, so they are
/// computed once per shape and repeated for the S noise samples (rows sample-major: row s * B + b
/// is shape b under sample s, as Batch::repeat).
struct NetInput {
    torch::Tensor points;      ///< B x P x n x 3
    torch::Tensor mask;        ///< B x P bool (true = real)
    torch::Tensor encoding;    ///< B x P x E (E = config.encoding_dim(); may be B x P x 0)
    torch::Tensor noise;       ///< (S * B) x P x noise_dim (may be (S * B) x P x 0)
    std::int64_t samples = 1;  ///< S
};

/// Repeats a B x ... tensor S times along dim 0, sample-major (Batch::repeat's order).
torch::Tensor repeat_samples(const torch::Tensor& t, std::int64_t samples);

/// Network input for a batch: encoding from config; noise (S * B) x P x noise_dim, or undefined
/// for no noise (then samples must be 1 or noise_dim 0).
NetInput make_input(const Batch& batch, const ModelConfig& config, const torch::Tensor& noise,
                    std::int64_t samples = 1);

}  // namespace partasm::model
