// The order in which the network sees a shape's parts (ModelConfig::part_order,
// docs/model.md "Part order").
//
// The instance encoding's inter-class one-hot is the part's slot, and its intra-class one-hot
// is the class id, numbered in order of first appearance: both depend on the order of the parts.
// A kit's file order is arbitrary, but a data set's is not (synth writes seat, legs, ..., back in
// that order), so a network trained on the data set's order learns "slot 0 is the seat" and
// fails on any other order (measured: docs/model-card.md). With part_order "size" every shape's
// parts are sorted by their size in their canonical frames before the network sees them, in
// training and at inference alike, so the prediction does not depend on the input order.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "io/shape_record.h"

namespace partasm::model {

/// The "size" order of a record's parts: by decreasing sum of the canonical bounding-box
/// extents of the first `points` points of each cloud (0: all), then decreasing largest extent,
/// then equivalence id, then index. order[k] is the record index of network slot k. Depends only
/// on the parts' geometry (and, for exact ties, on the input order).
std::vector<std::size_t> size_part_order(const io::ShapeRecord& record, int points = 0);

/// "dataset" (the records' own order, models trained before part_order existed) or "size".
/// Throws Error(usage) for anything else.
void check_part_order(const std::string& part_order);

/// Records as the network sees them, and the way back to the callers' part order.
class NetworkOrder {
public:
    /// part_order "dataset" keeps the records (no copies); "size" permutes copies of them.
    NetworkOrder(const std::vector<const io::ShapeRecord*>& shapes, const std::string& part_order,
                 int points);
    const std::vector<const io::ShapeRecord*>& records() const { return ptrs_; }
    /// Rows of poses for shape i (network order) put back in the caller's part order.
    void restore(std::size_t i, io::PoseMatrix& poses) const;
    /// A per-part mask of shape i in the caller's order, in network order.
    std::vector<bool> to_network(std::size_t i, const std::vector<bool>& mask) const;

private:
    std::vector<io::ShapeRecord> copies_;
    std::vector<const io::ShapeRecord*> ptrs_;
    std::vector<std::vector<std::size_t>> orders_;  // empty: identity
};

}  // namespace partasm::model
