// The torch-free inference engine (model/engine/engine.h). Mirrors model/train/networks.cpp layer
// by layer; tensor names are those libtorch gives the modules (net.pointnet.l1.weight, ...).
#include "model/engine/engine.h"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <set>

#include "io/error.h"
#include "model/engine/part_order.h"
#include "model/engine/blas.h"
#include "pipeline/random.h"

namespace partasm::model {

std::vector<float> shape_noise(std::uint64_t seed, std::size_t index, int samples, int max_parts,
                               int noise_dim, bool zero_first) {
    const std::size_t per_sample =
        static_cast<std::size_t>(max_parts) * static_cast<std::size_t>(noise_dim);
    std::vector<float> out(per_sample * static_cast<std::size_t>(samples), 0.0f);
    for (int s = 0; s < samples; ++s) {
        if (zero_first && s == 0) continue;
        // Sample s of shape `index`: its own stream, so that adding samples keeps the others.
        pipeline::Random rng(pipeline::mix64(seed ^ pipeline::mix64(index)),
                             static_cast<std::uint64_t>(s));
        float* v = out.data() + per_sample * static_cast<std::size_t>(s);
        for (std::size_t k = 0; k < per_sample; ++k) {
            // Box-Muller; 1 - u lies in (0, 1].
            const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
            v[k] = static_cast<float>(std::sqrt(-2.0 * std::log(u1)) *
                                      std::cos(6.283185307179586 * u2));
        }
    }
    return out;
}

void check_placed_masks(const std::vector<const io::ShapeRecord*>& shapes,
                        const std::vector<std::vector<bool>>& placed) {
    if (placed.size() != shapes.size())
        throw Error(ErrorKind::usage, "predict_inprocess: one placed-mask per shape is needed");
    for (std::size_t i = 0; i < shapes.size(); ++i) {
        if (placed[i].size() != shapes[i]->part_count())
            throw Error(ErrorKind::usage, fmt::format("{}: placed mask has {} entries for {} parts",
                                                      shapes[i]->shape_id, placed[i].size(),
                                                      shapes[i]->part_count()));
        if (std::find(placed[i].begin(), placed[i].end(), true) == placed[i].end())
            throw Error(ErrorKind::usage,
                        fmt::format("{}: in-process assembly needs at least one placed part",
                                    shapes[i]->shape_id));
    }
}

namespace {

// Weights point into the model file's tensors, which the engine keeps (no copy).
struct Linear {
    int in = 0, out = 0;
    const float* w = nullptr;  // out x in, row-major (torch's layout)
    const float* b = nullptr;  // out
};
struct Norm {
    const float* g = nullptr;
    const float* b = nullptr;
};
struct Attention {
    Linear in_proj;  // 3d x d: rows [q; k; v]
    Linear out_proj;
};
struct EncoderLayer {
    Attention self_attn;
    Linear linear1, linear2;
    Norm norm1, norm2;
};
struct DecoderLayer {
    Attention self_attn, cross_attn;
    Linear linear1, linear2;
    Norm norm1, norm2, norm3;
};
struct PointNetW {
    Linear l1, l2, l3, l4;
};
struct PredictorW {
    Linear l1, l2, l3;
};

// Y (rows x out) = X (rows x in, leading dimension ldx) W^T + b, optionally ReLU.
void gemm_bias(const float* X, int rows, int in, int ldx, const float* W, const float* b, int out,
               float* Y, bool relu) {
    if (rows == 0) return;
    blas::sgemm_row_major(false, true, rows, out, in, 1.0f, X, ldx, W, in, 0.0f, Y, out);
    for (int r = 0; r < rows; ++r) {
        float* y = Y + static_cast<std::size_t>(r) * out;
        if (relu)
            for (int o = 0; o < out; ++o) y[o] = std::max(0.0f, y[o] + b[o]);
        else
            for (int o = 0; o < out; ++o) y[o] += b[o];
    }
}
void linear(const float* X, int rows, const Linear& L, float* Y, bool relu = false) {
    gemm_bias(X, rows, L.in, L.in, L.w, L.b, L.out, Y, relu);
}

// Post-norm residual: x = LayerNorm(x + y) over rows of d (eps 1e-5, as torch).
void add_norm(float* x, const float* y, int rows, int d, const Norm& n) {
    for (int r = 0; r < rows; ++r) {
        float* v = x + static_cast<std::size_t>(r) * d;
        const float* u = y + static_cast<std::size_t>(r) * d;
        double mean = 0;
        for (int k = 0; k < d; ++k) {
            v[k] += u[k];
            mean += v[k];
        }
        mean /= d;
        double var = 0;
        for (int k = 0; k < d; ++k) var += (v[k] - mean) * (v[k] - mean);
        var /= d;
        const double inv = 1.0 / std::sqrt(var + 1e-5);
        for (int k = 0; k < d; ++k)
            v[k] = static_cast<float>((v[k] - mean) * inv) * n.g[k] + n.b[k];
    }
}

// Multi-head attention of Lq queries over Lk keys/values (torch.nn.MultiheadAttention with a key
// padding mask): key_valid[j] false = ignored. A query row whose keys are all ignored gets zeros
// (libtorch gives NaN there; such rows are never used as results).
void attention(const Attention& A, const float* xq, int Lq, const float* xkv, int Lk,
               const std::vector<char>& key_valid, int heads, float* out) {
    const int d = A.out_proj.out, hd = d / heads;
    std::vector<float> q(static_cast<std::size_t>(Lq) * d),
        kv(static_cast<std::size_t>(Lk) * 2 * d), ctx(static_cast<std::size_t>(Lq) * d, 0.0f),
        score(static_cast<std::size_t>(Lk));
    gemm_bias(xq, Lq, d, d, A.in_proj.w, A.in_proj.b, d, q.data(), false);
    gemm_bias(xkv, Lk, d, d, A.in_proj.w + static_cast<std::size_t>(d) * d, A.in_proj.b + d, 2 * d,
              kv.data(), false);
    const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
    for (float& v : q) v *= scale;
    for (int h = 0; h < heads; ++h) {
        for (int i = 0; i < Lq; ++i) {
            const float* qi = q.data() + static_cast<std::size_t>(i) * d + h * hd;
            float best = -std::numeric_limits<float>::infinity();
            for (int j = 0; j < Lk; ++j) {
                if (!key_valid[j]) continue;
                const float* kj = kv.data() + static_cast<std::size_t>(j) * 2 * d + h * hd;
                float s = 0;
                for (int k = 0; k < hd; ++k) s += qi[k] * kj[k];
                score[j] = s;
                best = std::max(best, s);
            }
            if (best == -std::numeric_limits<float>::infinity()) continue;
            double sum = 0;
            for (int j = 0; j < Lk; ++j)
                if (key_valid[j]) {
                    score[j] = std::exp(score[j] - best);
                    sum += score[j];
                }
            float* ci = ctx.data() + static_cast<std::size_t>(i) * d + h * hd;
            for (int j = 0; j < Lk; ++j) {
                if (!key_valid[j]) continue;
                const float a = static_cast<float>(score[j] / sum);
                const float* vj = kv.data() + static_cast<std::size_t>(j) * 2 * d + d + h * hd;
                for (int k = 0; k < hd; ++k) ci[k] += a * vj[k];
            }
        }
    }
    linear(ctx.data(), Lq, A.out_proj, out);
}

// FFN + post-norm: x = norm(x + linear2(relu(linear1(x)))).
void feed_forward(float* x, int rows, const Linear& l1, const Linear& l2, const Norm& n) {
    std::vector<float> f(static_cast<std::size_t>(rows) * l1.out),
        g(static_cast<std::size_t>(rows) * l2.out);
    linear(x, rows, l1, f.data(), true);
    linear(f.data(), rows, l2, g.data());
    add_norm(x, g.data(), rows, l2.out, n);
}

// PosePredictor: rows x d -> rows x 7 [t (tanh), q (+[1,0,0,0], normalized)].
void predict_poses(const PredictorW& P, const float* x, int rows, float* pose) {
    std::vector<float> a(static_cast<std::size_t>(rows) * P.l1.out),
        b(static_cast<std::size_t>(rows) * P.l2.out), c(static_cast<std::size_t>(rows) * 7);
    linear(x, rows, P.l1, a.data(), true);
    linear(a.data(), rows, P.l2, b.data(), true);
    linear(b.data(), rows, P.l3, c.data());
    for (int r = 0; r < rows; ++r) {
        const float* y = c.data() + static_cast<std::size_t>(r) * 7;
        float* p = pose + static_cast<std::size_t>(r) * 7;
        for (int k = 0; k < 3; ++k) p[k] = std::tanh(y[k]);
        const float qw = y[3] + 1.0f;
        const float norm =
            std::max(std::sqrt(qw * qw + y[4] * y[4] + y[5] * y[5] + y[6] * y[6]), 1e-8f);
        p[3] = qw / norm;
        for (int k = 4; k < 7; ++k) p[k] = y[k] / norm;
    }
}

void identity_rows(float* pose, int rows) {
    for (int r = 0; r < rows; ++r) {
        float* p = pose + static_cast<std::size_t>(r) * 7;
        std::fill(p, p + 7, 0.0f);
        p[3] = 1.0f;
    }
}

// Reads the tensors of a model file into the engine's structs, checking names and shapes.
class TensorReader {
public:
    TensorReader(const io::SafetensorsFile& file, std::string what)
        : file_(file), what_(std::move(what)) {}

    /// The tensor's floats, in place in the file's bytes (F32 little-endian, as this machine).
    const float* get(const std::string& name, const std::vector<std::int64_t>& shape) {
        const io::NamedTensor* n = file_.find(name);
        if (!n)
            throw Error(ErrorKind::format, fmt::format("{}: tensor '{}' is missing", what_, name));
        if (n->shape != shape)
            throw Error(ErrorKind::format,
                        fmt::format("{}: tensor '{}' has shape [{}], the model needs [{}]", what_,
                                    name, fmt::join(n->shape, ", "), fmt::join(shape, ", ")));
        if (n->dtype != io::TensorDType::f32)
            throw Error(ErrorKind::format, fmt::format("{}: tensor '{}': dtype {}, expected F32",
                                                       what_, name, io::to_string(n->dtype)));
        const auto count = static_cast<std::size_t>(n->numel());
        if (count * 4 != n->bytes.size() || count == 0)
            throw Error(
                ErrorKind::format,
                fmt::format("{}: tensor '{}': byte size does not match its shape", what_, name));
        const auto* v = reinterpret_cast<const float*>(n->bytes.data());
        if (reinterpret_cast<std::uintptr_t>(v) % alignof(float) != 0)
            throw Error(ErrorKind::format,
                        fmt::format("{}: tensor '{}': misaligned data", what_, name));
        for (std::size_t k = 0; k < count; ++k)
            if (!std::isfinite(v[k]))
                throw Error(ErrorKind::format,
                            fmt::format("{}: tensor '{}' holds NaN or infinity", what_, name));
        used_.insert(name);
        return v;
    }
    Linear linear(const std::string& prefix, int in, int out) {
        Linear l;
        l.in = in;
        l.out = out;
        l.w = get(prefix + ".weight", {out, in});
        l.b = get(prefix + ".bias", {out});
        return l;
    }
    Norm norm(const std::string& prefix, int d) {
        return {get(prefix + ".weight", {d}), get(prefix + ".bias", {d})};
    }
    Attention attention(const std::string& prefix, int d) {
        Attention a;
        a.in_proj.in = d;
        a.in_proj.out = 3 * d;
        a.in_proj.w = get(prefix + ".in_proj_weight", {3 * d, d});
        a.in_proj.b = get(prefix + ".in_proj_bias", {3 * d});
        a.out_proj = linear(prefix + ".out_proj", d, d);
        return a;
    }
    PointNetW pointnet(const std::string& prefix, int d) {
        return {linear(prefix + ".l1", 3, 64), linear(prefix + ".l2", 64, 128),
                linear(prefix + ".l3", 128, 256), linear(prefix + ".l4", 256, d)};
    }
    PredictorW predictor(const std::string& prefix, int in) {
        return {linear(prefix + ".l1", in, 256), linear(prefix + ".l2", 256, 256),
                linear(prefix + ".l3", 256, 7)};
    }
    /// Every tensor of the file must have been read.
    void check_all_used() const {
        for (const io::NamedTensor& n : file_.tensors)
            if (!used_.count(n.name))
                throw Error(ErrorKind::format,
                            fmt::format("{}: unexpected tensor '{}'", what_, n.name));
    }

private:
    const io::SafetensorsFile& file_;
    std::string what_;
    std::set<std::string> used_;
};

}  // namespace

struct InferenceEngine::Weights {
    io::SafetensorsFile tensors;  // owns the bytes every Linear / Norm points into
    ModelConfig c;
    nlohmann::json info;
    EngineOptions options;
    bool inprocess = false;
    PointNetW pointnet;
    // transformer
    Linear input_proj;
    std::vector<Linear> layer_proj;
    std::vector<EncoderLayer> layers;
    // global
    Linear hidden;
    PredictorW predictor;
    // in-process decoder
    Linear dec_input_proj, dec_memory_pose_proj;
    std::vector<Linear> dec_layer_proj;
    std::vector<DecoderLayer> dec_layers;
    PredictorW dec_predictor;
};

namespace {

using Weights = InferenceEngine::Weights;

// One shape as the network sees it (make_batch's rules, without padding: P = its part count).
struct ShapeInput {
    const io::ShapeRecord* record = nullptr;
    int parts = 0;
    std::vector<float> encoding;  // P x E (unmasked: every part is real)
};

ShapeInput shape_input(const io::ShapeRecord& r, const ModelConfig& c) {
    const auto parts = static_cast<std::int64_t>(r.part_count());
    if (parts > c.max_parts)
        throw Error(ErrorKind::format, fmt::format("{}: {} parts, the model takes at most {}",
                                                   r.shape_id, parts, c.max_parts));
    if (parts == 0) throw Error(ErrorKind::format, fmt::format("{}: no parts", r.shape_id));
    if (static_cast<int>(r.points_per_part()) < c.points)
        throw Error(ErrorKind::format, fmt::format("{}: {} points per part, the model needs {}",
                                                   r.shape_id, r.points_per_part(), c.points));
    if (static_cast<std::int64_t>(r.points.size()) != parts || r.poses.rows() != parts ||
        static_cast<std::int64_t>(r.equivalence.size()) != parts)
        throw Error(ErrorKind::format, fmt::format("{}: inconsistent record sizes", r.shape_id));
    for (const io::PointMatrix& cloud : r.points)
        if (cloud.rows() < c.points)
            throw Error(ErrorKind::format, fmt::format("{}: {} points per part, the model needs {}",
                                                       r.shape_id, cloud.rows(), c.points));
    ShapeInput in;
    in.record = &r;
    in.parts = static_cast<int>(parts);
    const int E = c.encoding_dim(), M = c.max_parts;
    in.encoding.assign(static_cast<std::size_t>(parts) * E, 0.0f);
    for (int i = 0; i < in.parts; ++i) {
        float* e = in.encoding.data() + static_cast<std::size_t>(i) * E;
        int offset = 0;
        if (c.encoding == EncodingMode::inter || c.encoding == EncodingMode::both) {
            e[std::clamp(i, 0, M - 1)] = 1.0f;
            offset = M;
        }
        if (c.encoding == EncodingMode::intra || c.encoding == EncodingMode::both) {
            const long eq = std::min<long>(r.equivalence[static_cast<std::size_t>(i)], M - 1);
            e[offset + std::clamp<long>(eq, 0, M - 1)] = 1.0f;
        }
    }
    return in;
}

// Encoding rows of parts with valid[i] false set to zero (instance_encoding's mask).
std::vector<float> masked_encoding(const ShapeInput& in, int E, const std::vector<char>& valid) {
    std::vector<float> e = in.encoding;
    for (int i = 0; i < in.parts; ++i)
        if (!valid[static_cast<std::size_t>(i)])
            std::fill_n(e.begin() + static_cast<std::ptrdiff_t>(i) * E, E, 0.0f);
    return e;
}

struct PointNetScratch {
    std::vector<float> h1, h2, h3, h4;
};

// PointNet features of every part (P x d): chunks of points run through all layers and are
// max-pooled, in parallel over (part, chunk).
std::vector<float> pointnet_features(const Weights& w, const ShapeInput& in) {
    const int d = w.c.d_model, n = w.c.points, C = std::max(1, std::min(w.options.chunk_points, n));
    const int chunks = (n + C - 1) / C;
    const int tasks = in.parts * chunks;
    std::vector<float> partial(static_cast<std::size_t>(tasks) * d);
    tbb::enumerable_thread_specific<PointNetScratch> scratch;
    const PointNetW& pn = w.pointnet;
    tbb::parallel_for(0, tasks, [&](int t) {
        const int part = t / chunks, c0 = (t % chunks) * C, rows = std::min(C, n - c0);
        PointNetScratch& s = scratch.local();
        s.h1.resize(static_cast<std::size_t>(C) * 64);
        s.h2.resize(static_cast<std::size_t>(C) * 128);
        s.h3.resize(static_cast<std::size_t>(C) * 256);
        s.h4.resize(static_cast<std::size_t>(C) * d);
        const float* x = in.record->points[static_cast<std::size_t>(part)].data() +
                         static_cast<std::size_t>(c0) * 3;
        // 3 -> 64: K = 3 is too thin for a GEMM.
        for (int r = 0; r < rows; ++r) {
            const float* p = x + static_cast<std::size_t>(r) * 3;
            float* y = s.h1.data() + static_cast<std::size_t>(r) * 64;
            for (int o = 0; o < 64; ++o) {
                const float* wr = pn.l1.w + o * 3;
                y[o] = std::max(0.0f, pn.l1.b[o] + wr[0] * p[0] + wr[1] * p[1] + wr[2] * p[2]);
            }
        }
        linear(s.h1.data(), rows, pn.l2, s.h2.data(), true);
        linear(s.h2.data(), rows, pn.l3, s.h3.data(), true);
        blas::sgemm_row_major(false, true, rows, d, 256, 1.0f, s.h3.data(), 256, pn.l4.w, 256, 0.0f,
                              s.h4.data(), d);
        float* m = partial.data() + static_cast<std::size_t>(t) * d;
        std::copy(s.h4.begin(), s.h4.begin() + d, m);
        for (int r = 1; r < rows; ++r) {
            const float* y = s.h4.data() + static_cast<std::size_t>(r) * d;
            for (int k = 0; k < d; ++k) m[k] = std::max(m[k], y[k]);
        }
    });
    // max(x W^T) + b = max(x W^T + b): the bias after the pool.
    std::vector<float> f(static_cast<std::size_t>(in.parts) * d);
    for (int p = 0; p < in.parts; ++p) {
        float* out = f.data() + static_cast<std::size_t>(p) * d;
        const float* first = partial.data() + static_cast<std::size_t>(p) * chunks * d;
        std::copy(first, first + d, out);
        for (int c = 1; c < chunks; ++c) {
            const float* m = first + static_cast<std::size_t>(c) * d;
            for (int k = 0; k < d; ++k) out[k] = std::max(out[k], m[k]);
        }
        for (int k = 0; k < d; ++k) out[k] += pn.l4.b[k];
    }
    return f;
}

// rows x (a | b | c) concatenation.
std::vector<float> concat_rows(int rows,
                               std::initializer_list<std::pair<const float*, int>> blocks) {
    int width = 0;
    for (const auto& b : blocks) width += b.second;
    std::vector<float> out(static_cast<std::size_t>(rows) * width);
    for (int r = 0; r < rows; ++r) {
        float* o = out.data() + static_cast<std::size_t>(r) * width;
        for (const auto& [ptr, wd] : blocks) {
            if (wd == 0) continue;
            std::copy(ptr + static_cast<std::size_t>(r) * wd,
                      ptr + static_cast<std::size_t>(r + 1) * wd, o);
            o += wd;
        }
    }
    return out;
}

// The transformer encoder for one noise sample: P rows. Returns the per-layer poses (P x 7 each)
// and the last layer's features in `features`.
std::vector<std::vector<float>> encoder_forward(const Weights& w, const std::vector<float>& f,
                                                const float* noise,
                                                const std::vector<float>& encoding,
                                                const std::vector<char>& valid, int P,
                                                std::vector<float>* features) {
    const ModelConfig& c = w.c;
    const int d = c.d_model, E = c.encoding_dim();
    std::vector<float> h(static_cast<std::size_t>(P) * d), x(static_cast<std::size_t>(P) * d),
        a(static_cast<std::size_t>(P) * d), pose(static_cast<std::size_t>(P) * 7);
    {
        const std::vector<float> in = concat_rows(P, {{f.data(), d}, {noise, c.noise_dim}});
        linear(in.data(), P, w.input_proj, h.data());
    }
    identity_rows(pose.data(), P);
    std::vector<std::vector<float>> out;
    for (int l = 0; l < c.layers; ++l) {
        const std::vector<float> in =
            concat_rows(P, {{h.data(), d}, {pose.data(), 7}, {encoding.data(), E}});
        linear(in.data(), P, w.layer_proj[static_cast<std::size_t>(l)], x.data());
        const EncoderLayer& L = w.layers[static_cast<std::size_t>(l)];
        attention(L.self_attn, x.data(), P, x.data(), P, valid, c.heads, a.data());
        add_norm(x.data(), a.data(), P, d, L.norm1);
        feed_forward(x.data(), P, L.linear1, L.linear2, L.norm2);
        h.swap(x);
        predict_poses(w.predictor, h.data(), P, pose.data());
        out.push_back(pose);
    }
    if (features) *features = h;
    return out;
}

std::vector<std::vector<float>> global_forward(const Weights& w, const std::vector<float>& f,
                                               const float* noise,
                                               const std::vector<float>& encoding, int P) {
    const ModelConfig& c = w.c;
    const int d = c.d_model;
    std::vector<float> g(static_cast<std::size_t>(P) * d);
    for (int k = 0; k < d; ++k) {
        float m = -1e30f;
        for (int p = 0; p < P; ++p) m = std::max(m, f[static_cast<std::size_t>(p) * d + k]);
        for (int p = 0; p < P; ++p) g[static_cast<std::size_t>(p) * d + k] = m;
    }
    const std::vector<float> in = concat_rows(
        P,
        {{f.data(), d}, {g.data(), d}, {noise, c.noise_dim}, {encoding.data(), c.encoding_dim()}});
    std::vector<float> h(static_cast<std::size_t>(P) * d), pose(static_cast<std::size_t>(P) * 7);
    linear(in.data(), P, w.hidden, h.data(), true);
    predict_poses(w.predictor, h.data(), P, pose.data());
    return {pose};
}

io::PoseMatrix to_pose_matrix(const std::vector<float>& rows, int P) {
    io::PoseMatrix m(P, 7);
    std::copy(rows.begin(), rows.begin() + static_cast<std::ptrdiff_t>(P) * 7, m.data());
    return m;
}

void check_options(const PredictOptions& o) {
    if (o.samples < 1) throw Error(ErrorKind::usage, "predict: samples must be >= 1");
    if (o.batch_size < 1) throw Error(ErrorKind::usage, "predict: batch_size must be >= 1");
    if (o.device != "cpu" && o.device != "auto")
        throw Error(
            ErrorKind::usage,
            fmt::format("device '{}': the inference engine runs on the CPU only", o.device));
}

}  // namespace

InferenceEngine::InferenceEngine(std::shared_ptr<const Weights> weights) : w_(std::move(weights)) {}
InferenceEngine::InferenceEngine(InferenceEngine&&) noexcept = default;
InferenceEngine& InferenceEngine::operator=(InferenceEngine&&) noexcept = default;
InferenceEngine::~InferenceEngine() = default;

InferenceEngine InferenceEngine::load(const std::string& path, const EngineOptions& options) {
    return from_contents(read_model_file(path), options);
}

InferenceEngine InferenceEngine::from_contents(ModelFileContents m, const EngineOptions& options) {
    blas::ensure_loaded();
    auto w = std::make_shared<Weights>();
    w->tensors = std::move(m.tensors);
    w->c = m.config;
    w->info = std::move(m.info);
    w->options = options;
    w->inprocess = m.inprocess;
    const ModelConfig& c = w->c;
    const int d = c.d_model, E = c.encoding_dim();
    TensorReader r(w->tensors, m.weights_path);
    w->pointnet = r.pointnet("net.pointnet", d);
    if (c.architecture == Architecture::global) {
        w->hidden = r.linear("net.hidden", 2 * d + c.noise_dim + E, d);
    } else {
        w->input_proj = r.linear("net.input_proj", d + c.noise_dim, d);
        for (int l = 0; l < c.layers; ++l) {
            const std::string p = fmt::format("net.layers.{}", l);
            w->layer_proj.push_back(r.linear(fmt::format("net.layer_proj.{}", l), d + 7 + E, d));
            w->layers.push_back({r.attention(p + ".self_attn", d),
                                 r.linear(p + ".linear1", d, c.ff_dim),
                                 r.linear(p + ".linear2", c.ff_dim, d), r.norm(p + ".norm1", d),
                                 r.norm(p + ".norm2", d)});
        }
    }
    w->predictor = r.predictor("net.predictor", d);
    if (m.inprocess) {
        if (c.architecture != Architecture::transformer)
            throw Error(ErrorKind::format,
                        fmt::format("{}: an in-process model needs the transformer", m.json_path));
        w->dec_input_proj = r.linear("decoder.input_proj", d + c.noise_dim, d);
        w->dec_memory_pose_proj = r.linear("decoder.memory_pose_proj", 7, d);
        for (int l = 0; l < c.decoder_layers; ++l) {
            const std::string p = fmt::format("decoder.layers.{}", l);
            w->dec_layer_proj.push_back(
                r.linear(fmt::format("decoder.layer_proj.{}", l), d + 7 + E, d));
            w->dec_layers.push_back(
                {r.attention(p + ".self_attn", d), r.attention(p + ".multihead_attn", d),
                 r.linear(p + ".linear1", d, c.ff_dim), r.linear(p + ".linear2", c.ff_dim, d),
                 r.norm(p + ".norm1", d), r.norm(p + ".norm2", d), r.norm(p + ".norm3", d)});
        }
        w->dec_predictor = r.predictor("decoder.predictor", d);
    }
    r.check_all_used();
    return InferenceEngine(std::move(w));
}

const ModelConfig& InferenceEngine::config() const { return w_->c; }
const nlohmann::json& InferenceEngine::info() const { return w_->info; }
bool InferenceEngine::has_inprocess_decoder() const { return w_->inprocess; }

std::vector<ShapePrediction> InferenceEngine::predict(
    const std::vector<const io::ShapeRecord*>& given, const PredictOptions& o) const {
    check_options(o);
    const Weights& w = *w_;
    const ModelConfig& c = w.c;
    const NetworkOrder order(given, c.part_order, c.points);  // model/engine/part_order.h
    const std::vector<const io::ShapeRecord*>& shapes = order.records();
    std::vector<ShapeInput> inputs;
    for (const io::ShapeRecord* r : shapes) inputs.push_back(shape_input(*r, c));
    std::vector<ShapePrediction> out(shapes.size());
    const std::size_t per_sample =
        static_cast<std::size_t>(c.max_parts) * static_cast<std::size_t>(c.noise_dim);
    tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t i) {
        const ShapeInput& in = inputs[i];
        const int P = in.parts;
        const std::vector<float> f = pointnet_features(w, in);
        const std::vector<float> noise =
            shape_noise(o.seed, i, o.samples, c.max_parts, c.noise_dim, o.zero_noise_first);
        const std::vector<char> valid(static_cast<std::size_t>(P), 1);
        ShapePrediction& pred = out[i];
        pred.poses.resize(static_cast<std::size_t>(o.samples));
        tbb::parallel_for(0, o.samples, [&](int s) {
            // The first P slots of the sample's max_parts x noise_dim noise (as the padded batch).
            const float* ns = noise.data() + per_sample * static_cast<std::size_t>(s);
            const std::vector<std::vector<float>> layers =
                c.architecture == Architecture::global
                    ? global_forward(w, f, ns, in.encoding, P)
                    : encoder_forward(w, f, ns, in.encoding, valid, P, nullptr);
            for (const std::vector<float>& l : layers) {
                pred.poses[static_cast<std::size_t>(s)].push_back(to_pose_matrix(l, P));
                order.restore(i, pred.poses[static_cast<std::size_t>(s)].back());
            }
        });
    });
    return out;
}

std::vector<std::vector<io::PoseMatrix>> InferenceEngine::predict_inprocess(
    const std::vector<const io::ShapeRecord*>& given,
    const std::vector<std::vector<bool>>& given_placed, const PredictOptions& o) const {
    check_options(o);
    const Weights& w = *w_;
    if (!w.inprocess)
        throw Error(ErrorKind::usage,
                    "predict_inprocess: this model has no in-process decoder (stage assembly)");
    check_placed_masks(given, given_placed);  // model/engine/prediction.h
    const ModelConfig& c = w.c;
    const NetworkOrder order(given, c.part_order, c.points);  // model/engine/part_order.h
    const std::vector<const io::ShapeRecord*>& shapes = order.records();
    std::vector<std::vector<bool>> placed;
    for (std::size_t i = 0; i < given.size(); ++i)
        placed.push_back(order.to_network(i, given_placed[i]));
    const int d = c.d_model, E = c.encoding_dim();
    std::vector<ShapeInput> inputs;
    for (std::size_t i = 0; i < shapes.size(); ++i) inputs.push_back(shape_input(*shapes[i], c));
    std::vector<std::vector<io::PoseMatrix>> out(shapes.size());
    const std::size_t per_sample =
        static_cast<std::size_t>(c.max_parts) * static_cast<std::size_t>(c.noise_dim);
    tbb::parallel_for(std::size_t(0), shapes.size(), [&](std::size_t i) {
        const ShapeInput& in = inputs[i];
        const io::ShapeRecord& rec = *in.record;
        const int P = in.parts;
        std::vector<char> is_placed(static_cast<std::size_t>(P)),
            is_query(static_cast<std::size_t>(P));
        for (int p = 0; p < P; ++p) {
            is_placed[static_cast<std::size_t>(p)] = placed[i][static_cast<std::size_t>(p)] ? 1 : 0;
            is_query[static_cast<std::size_t>(p)] = placed[i][static_cast<std::size_t>(p)] ? 0 : 1;
        }
        const std::vector<float> f = pointnet_features(w, in);
        // Memory: the encoder over the placed parts (zero noise, one sample), plus their known
        // poses.
        std::vector<float> memory;
        const std::vector<float> zero_noise(per_sample, 0.0f);
        encoder_forward(w, f, zero_noise.data(), masked_encoding(in, E, is_placed), is_placed, P,
                        &memory);
        std::vector<float> record_poses(static_cast<std::size_t>(P) * 7),
            mem_pose(static_cast<std::size_t>(P) * d);
        for (int p = 0; p < P; ++p)
            for (int k = 0; k < 7; ++k)
                record_poses[static_cast<std::size_t>(p) * 7 + k] = rec.poses(p, k);
        linear(record_poses.data(), P, w.dec_memory_pose_proj, mem_pose.data());
        for (std::size_t k = 0; k < memory.size(); ++k) memory[k] += mem_pose[k];
        const std::vector<float> enc_q = masked_encoding(in, E, is_query);
        const std::vector<float> noise =
            shape_noise(o.seed, i, o.samples, c.max_parts, c.noise_dim, o.zero_noise_first);
        out[i].resize(static_cast<std::size_t>(o.samples));
        tbb::parallel_for(0, o.samples, [&](int s) {
            const float* ns = noise.data() + per_sample * static_cast<std::size_t>(s);
            std::vector<float> h(static_cast<std::size_t>(P) * d), x(h.size()), a(h.size()),
                pose(static_cast<std::size_t>(P) * 7);
            {
                const std::vector<float> hin = concat_rows(P, {{f.data(), d}, {ns, c.noise_dim}});
                linear(hin.data(), P, w.dec_input_proj, h.data());
            }
            identity_rows(pose.data(), P);
            for (int l = 0; l < c.decoder_layers; ++l) {
                const std::vector<float> lin =
                    concat_rows(P, {{h.data(), d}, {pose.data(), 7}, {enc_q.data(), E}});
                linear(lin.data(), P, w.dec_layer_proj[static_cast<std::size_t>(l)], x.data());
                const DecoderLayer& L = w.dec_layers[static_cast<std::size_t>(l)];
                attention(L.self_attn, x.data(), P, x.data(), P, is_query, c.heads, a.data());
                add_norm(x.data(), a.data(), P, d, L.norm1);
                attention(L.cross_attn, x.data(), P, memory.data(), P, is_placed, c.heads,
                          a.data());
                add_norm(x.data(), a.data(), P, d, L.norm2);
                feed_forward(x.data(), P, L.linear1, L.linear2, L.norm3);
                h.swap(x);
                predict_poses(w.dec_predictor, h.data(), P, pose.data());
            }
            // Placed parts keep their record poses.
            for (int p = 0; p < P; ++p)
                if (is_placed[static_cast<std::size_t>(p)])
                    for (int k = 0; k < 7; ++k)
                        pose[static_cast<std::size_t>(p) * 7 + k] = rec.poses(p, k);
            out[i][static_cast<std::size_t>(s)] = to_pose_matrix(pose, P);
            order.restore(i, out[i][static_cast<std::size_t>(s)]);
        });
    });
    return out;
}

}  // namespace partasm::model
