// Farthest-point sampling: picks a subset of points that covers a point set evenly.
#pragma once

#include <vector>

#include "io/scene.h"

namespace partasm::pipeline {

/// Greedy farthest-point sampling of `count` rows of `points` (N x 3, any frame).
///
/// The first pick is the point farthest from the centroid of all points (lowest index on
/// ties); each next pick is the point farthest from those picked so far (lowest index on
/// ties), so the result is deterministic. Returns `count` distinct row indices in pick order.
/// Cost O(N * count). Precondition: 0 <= count <= N (PARTASM_ASSERT).
std::vector<int> farthest_point_sampling(const io::MatrixX3f& points, int count);

}  // namespace partasm::pipeline
