// `partasm eval`: metrics of a model on a data split, selection rules, in-process assembly.
#include "model/train/evaluate.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <sstream>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/image.h"
#include "io/sha256.h"
#include "model/train/assembly_model.h"
#include "model/train/chamfer.h"
#include "model/engine/retrieval.h"
#include "pipeline/assembly/kit.h"
#include "pipeline/assembly/score.h"

namespace partasm::model {

namespace fs = std::filesystem;

namespace {

// Sums of one table row.
struct Agg {
    MetricTotals totals;
    double dgl_sum = 0.0;
    void add(const ShapeScore& s, double dgl) {
        totals.add(s);
        dgl_sum += dgl;
    }
};

using AggByCategory = std::map<std::string, Agg>;  // "" = all shapes

void add(AggByCategory& a, const std::string& category, const ShapeScore& s, double dgl) {
    a[""].add(s, dgl);
    a[category.empty() ? "(none)" : category].add(s, dgl);
}

pipeline::MetricRow make_row(const std::string& name, const Agg& a) {
    pipeline::MetricRow r;
    r.name = name;
    r.shapes = a.totals.shapes;
    r.parts = a.totals.parts;
    r.contacts = a.totals.contacts;
    r.scd = a.totals.mean_scd();
    r.scd_dgl = a.totals.shapes ? a.dgl_sum / double(a.totals.shapes) : 0.0;
    r.pa = a.totals.pooled_pa();
    r.pa_per_shape = a.totals.per_shape_pa();
    r.ca = a.totals.ca();
    r.ca_sym = a.totals.ca_sym();
    return r;
}

pipeline::MetricTable make_table(const std::string& title, const std::string& note,
                                 const AggByCategory& a) {
    pipeline::MetricTable t{title, note, {}};
    for (const auto& [cat, agg] : a)
        if (!cat.empty()) t.rows.push_back(make_row(cat, agg));
    if (a.count("")) t.rows.push_back(make_row("all", a.at("")));
    return t;
}

// Squared distances of each row of a (N x 3) to its nearest row of b (M x 3), summed.
double nearest_sum(const torch::Tensor& a, const torch::Tensor& b) {
    const torch::Tensor idx = nearest_indices(a.unsqueeze(0), b.unsqueeze(0), {}).squeeze(0);
    return (a - b.index_select(0, idx)).square().sum(-1).sum().item<double>();
}

torch::Tensor to_tensor(const io::PointMatrix& m) {
    return torch::from_blob(const_cast<float*>(m.data()), {m.rows(), 3}, torch::kFloat32).clone();
}

struct PaDelta {
    double mean = 0, low = 0, high = 0;  // pooled PA difference, 0..1, and its 95 % interval
};

// Pooled PA difference of a rule against the zero-noise sample, and a 95 % percentile interval
// from a paired bootstrap over shapes (fixed seed: the report is deterministic).
PaDelta bootstrap_pa_delta(const std::vector<std::pair<int, int>>& gain) {
    PaDelta d;
    if (gain.empty()) return d;
    const auto pooled = [&](const std::vector<std::size_t>* idx) {
        long long g = 0, p = 0;
        for (std::size_t k = 0; k < gain.size(); ++k) {
            const auto& e = gain[idx ? (*idx)[k] : k];
            g += e.first;
            p += e.second;
        }
        return p ? double(g) / double(p) : 0.0;
    };
    d.mean = pooled(nullptr);
    std::mt19937_64 rng(1);
    std::uniform_int_distribution<std::size_t> pick(0, gain.size() - 1);
    std::vector<double> boots;
    std::vector<std::size_t> idx(gain.size());
    for (int b = 0; b < 2000; ++b) {
        for (std::size_t& i : idx) i = pick(rng);
        boots.push_back(pooled(&idx));
    }
    std::sort(boots.begin(), boots.end());
    d.low = boots[50];
    d.high = boots[1949];
    return d;
}

struct ShapeOutcome {
    std::size_t index = 0;  // into the evaluated records
    int sample = 0;         // chosen by SCD
    ShapeScore score;
    io::PoseMatrix poses;
    std::optional<io::TemplateSource> source;  // the template the chosen sample copied (a library)
    // The zero-noise sample's per-part Chamfer with the true translations, and with the true
    // rotations (pipeline::ShapeRow).
    std::vector<double> part_cd_rotations, part_cd_translations;
};

struct ModelResults {
    std::string stage;
    AggByCategory best_per_metric, by_scd, zero_noise, inprocess;
    // Diagnostics of the zero-noise sample: its rotations with the true translations, and the
    // true rotations with its translations (which of the two is wrong).
    AggByCategory rotation_only, translation_only;
    // Per selection rule (pipeline/assembly/score.h): the kept candidate's metrics, and per shape
    // (kept candidate's correct parts - zero-noise candidate's, parts) for the paired bootstrap.
    std::map<pipeline::SelectionRule, AggByCategory> by_rule;
    std::map<pipeline::SelectionRule, std::vector<std::pair<int, int>>> rule_gain;
    std::map<pipeline::SelectionRule, int> rule_changed;
    std::vector<ShapeOutcome> outcomes;
    int inprocess_skipped = 0;  // one-part shapes, left out of the in-process table
};

// The reference pads every shape to 20 slots, whatever the model's max_parts.
constexpr int kReferenceMaxParts = 20;

/// Metrics of every sample s of every shape b of one chunk: scores[s][b], and the DGL-Net
/// chamfer distance dgl[s][b].
struct ChunkScores {
    std::vector<std::vector<ShapeScore>> scores;
    std::vector<std::vector<double>> dgl;
};

ChunkScores score_chunk(const std::vector<const io::ShapeRecord*>& ptrs,
                        const std::vector<ShapePrediction>& pred, int samples,
                        const MetricOptions& mo, int n) {
    constexpr int max_parts = kReferenceMaxParts;
    const std::size_t b_count = ptrs.size();
    ChunkScores c;
    c.scores.resize(std::size_t(samples));
    c.dgl.assign(std::size_t(samples), std::vector<double>(b_count));
    for (int s = 0; s < samples; ++s) {
        std::vector<io::PoseMatrix> ps;
        for (std::size_t b = 0; b < b_count; ++b) ps.push_back(pred[b].final_poses(std::size_t(s)));
        c.scores[std::size_t(s)] = score_shapes(ptrs, ps, mo);
        for (std::size_t b = 0; b < b_count; ++b)
            c.dgl[std::size_t(s)][b] =
                dgl_shape_chamfer(posed_points(*ptrs[b], ps[b], n),
                                  posed_points(*ptrs[b], ptrs[b]->poses, n), max_parts, n);
    }
    return c;
}

/// One line of the candidates file: per sample, its metrics and its ground-truth-free scores (and
/// the template it copied, a template library).
void write_candidates_line(std::ostream& out, const io::ShapeRecord& r, const ShapePrediction& pred,
                           const ChunkScores& c, std::size_t b,
                           const std::vector<pipeline::AssemblyScore>& cand, int samples) {
    nlohmann::json line = {{"shape_id", r.shape_id},
                           {"category", r.category},
                           {"parts", r.part_count()},
                           {"samples", nlohmann::json::array()}};
    for (int s = 0; s < samples; ++s) {
        const ShapeScore& sc = c.scores[std::size_t(s)][b];
        const pipeline::AssemblyScore& a = cand[std::size_t(s)];
        line["samples"].push_back({{"scd", sc.scd},
                                   {"parts_correct", sc.parts_correct},
                                   {"contacts", sc.contacts},
                                   {"contacts_correct", sc.contacts_correct},
                                   {"contacts_correct_sym", sc.contacts_correct_sym},
                                   {"penetrating_pairs", a.penetrating_pairs},
                                   {"contact_pairs", a.contact_pairs},
                                   {"components", a.components},
                                   {"inside_fraction", a.inside_fraction},
                                   {"agreement", a.agreement},
                                   {"asymmetry", a.asymmetry},
                                   {"mean_gap", a.mean_gap},
                                   {"max_gap", a.max_gap},
                                   {"max_penetration", a.max_penetration}});
        if (std::size_t(s) < pred.sources.size()) {
            const io::TemplateSource& t = pred.sources[std::size_t(s)];
            line["samples"].back()["template"] = {{"id", t.id}, {"cost", t.cost}};
        }
    }
    out << line.dump() << '\n';
}

// What `assemble --samples K` keeps: the candidate chosen without ground truth
// (pipeline/assembly/score.h), scored against the truth. Needs the records' normals.
void add_selection_rules(ModelResults& res, const io::ShapeRecord& r, const ShapePrediction& pred,
                         const ChunkScores& c, std::size_t b, int samples,
                         std::ostream* candidates) {
    const std::string& cat = r.category;
    pipeline::PreparedKit kit;
    kit.record = r;
    std::vector<io::PoseMatrix> poses;
    for (int s = 0; s < samples; ++s) poses.push_back(pred.final_poses(std::size_t(s)));
    const std::vector<pipeline::AssemblyScore> cand = pipeline::score_candidates(kit, poses);
    if (candidates) write_candidates_line(*candidates, r, pred, c, b, cand, samples);
    for (const pipeline::SelectionRule rule : pipeline::all_selection_rules()) {
        const std::size_t chosen = std::size_t(pipeline::select_assembly(cand, rule));
        add(res.by_rule[rule], cat, c.scores[chosen][b], c.dgl[chosen][b]);
        res.rule_gain[rule].emplace_back(
            c.scores[chosen][b].parts_correct - c.scores[0][b].parts_correct, c.scores[0][b].parts);
        res.rule_changed[rule] += chosen != 0;
    }
}

/// Adds shape b of a chunk (record `r`, index `index` into the evaluated records) to every table
/// and to the outcomes.
void add_shape(ModelResults& res, const io::ShapeRecord& r, std::size_t index,
               const ShapePrediction& pred, const ChunkScores& c, std::size_t b, int samples,
               std::ostream* candidates, const MetricOptions& mo, int n) {
    const auto& scores = c.scores;
    const auto& dgl = c.dgl;
    const std::string& cat = r.category;
    // The reference picks the best sample separately per metric.
    ShapeScore best = scores[0][b];
    double best_dgl = dgl[0][b];
    int by_scd = 0;
    for (int s = 1; s < samples; ++s) {
        const ShapeScore& sc = scores[std::size_t(s)][b];
        best.scd = std::min(best.scd, sc.scd);
        best.parts_correct = std::max(best.parts_correct, sc.parts_correct);
        best.contacts_correct = std::max(best.contacts_correct, sc.contacts_correct);
        best.contacts_correct_sym = std::max(best.contacts_correct_sym, sc.contacts_correct_sym);
        best_dgl = std::min(best_dgl, dgl[std::size_t(s)][b]);
        if (sc.scd < scores[std::size_t(by_scd)][b].scd) by_scd = s;
    }
    add(res.best_per_metric, cat, best, best_dgl);
    add(res.by_scd, cat, scores[std::size_t(by_scd)][b], dgl[std::size_t(by_scd)][b]);
    add(res.zero_noise, cat, scores[0][b], dgl[0][b]);
    std::vector<double> swapped_cd[2];
    {
        // Each predicted part is paired with the true part of its class nearest to it (identical
        // parts may trade places), and the halves are swapped between the pair.
        const io::PoseMatrix& p0 = pred.final_poses(0);
        const auto P = Eigen::Index(r.part_count());
        std::vector<bool> used(std::size_t(P), false);
        io::PoseMatrix rotation_only = p0, translation_only = p0;
        for (Eigen::Index i = 0; i < P; ++i) {
            Eigen::Index best = i;
            float best_d = std::numeric_limits<float>::infinity();
            for (Eigen::Index j = 0; j < P; ++j) {
                if (used[std::size_t(j)] ||
                    r.equivalence[std::size_t(j)] != r.equivalence[std::size_t(i)])
                    continue;
                const float d = (p0.row(i).head<3>() - r.poses.row(j).head<3>()).squaredNorm();
                if (d < best_d) best_d = d, best = j;
            }
            used[std::size_t(best)] = true;
            rotation_only.row(i).head<3>() = r.poses.row(best).head<3>();
            translation_only.row(i).tail<4>() = r.poses.row(best).tail<4>();
        }
        const std::vector<ShapeScore> sc =
            score_shapes({&r, &r}, {rotation_only, translation_only}, mo);
        swapped_cd[0].assign(sc[0].part_chamfer.begin(), sc[0].part_chamfer.end());
        swapped_cd[1].assign(sc[1].part_chamfer.begin(), sc[1].part_chamfer.end());
        const io::PointMatrix truth = posed_points(r, r.poses, n);
        add(res.rotation_only, cat, sc[0],
            dgl_shape_chamfer(posed_points(r, rotation_only, n), truth, kReferenceMaxParts, n));
        add(res.translation_only, cat, sc[1],
            dgl_shape_chamfer(posed_points(r, translation_only, n), truth, kReferenceMaxParts, n));
    }
    if (r.normals.size() == r.part_count())
        add_selection_rules(res, r, pred, c, b, samples, candidates);
    res.outcomes.push_back(
        {index, by_scd, scores[std::size_t(by_scd)][b], pred.final_poses(std::size_t(by_scd)),
         std::size_t(by_scd) < pred.sources.size()
             ? std::optional<io::TemplateSource>(pred.sources[std::size_t(by_scd)])
             : std::nullopt,
         std::move(swapped_cd[0]), std::move(swapped_cd[1])});
}

// Paper Eq. 12: each part removed in turn and placed by the decoder among the others'
// true poses; the metrics of that one part, averaged over the parts of the shape.
void evaluate_inprocess(ModelResults& res, const Predictor& model,
                        const std::vector<io::ShapeRecord>& records, const PredictOptions& po,
                        const MetricOptions& mo, int n, pipeline::ProgressOptions progress) {
    constexpr int max_parts = kReferenceMaxParts;
    PredictOptions ip = po;
    ip.samples = 1;
    std::atomic<std::size_t> done{0};
    progress.prefix += "in-process: ";
    pipeline::ProgressDisplay display(records.size(), progress, done);
    for (const io::ShapeRecord& r : records) {
        ++done;  // counted as it starts: the display never waits on the last shape
        const std::size_t p = r.part_count();
        // A one-part shape has nothing to place its part among: no in-process metric.
        if (p < 2) {
            ++res.inprocess_skipped;
            continue;
        }
        std::vector<const io::ShapeRecord*> copies(p, &r);
        std::vector<std::vector<bool>> placed(p, std::vector<bool>(p, true));
        for (std::size_t i = 0; i < p; ++i) placed[i][i] = false;
        const auto pred = model.predict_inprocess(copies, placed, ip);
        std::vector<io::PoseMatrix> ps;
        for (const auto& s : pred) ps.push_back(s.at(0));
        const ShapeScore agg = inprocess_score(r, score_shapes(copies, ps, mo));
        double dgl_sum = 0;
        for (std::size_t i = 0; i < p; ++i)
            dgl_sum += dgl_shape_chamfer(posed_points(r, ps[i], n), posed_points(r, r.poses, n),
                                         max_parts, n);
        add(res.inprocess, r.category, agg, dgl_sum / double(p));
    }
}

// A network (model.json of format partasm-model) or a template library (partasm-templates).
std::shared_ptr<const Predictor> load_predictor(const std::string& path) {
    if (TemplateLibrary::is_library(path)) return RetrievalPredictor::load(path);
    return std::make_shared<const AssemblyModel>(AssemblyModel::load(path));
}

ModelResults evaluate_model(const Predictor& model, const std::vector<io::ShapeRecord>& records,
                            const EvalOptions& o, bool with_inprocess, std::ostream* candidates,
                            const std::string& label = "",
                            const std::string& leave_out_dataset = "") {
    ModelResults res;
    res.stage = model.stage();
    const int n = model.config().points;
    PredictOptions po;
    po.samples = o.samples;
    po.seed = o.seed;
    po.zero_noise_first = true;
    po.batch_size = o.batch_size;
    po.device = o.device;
    po.own_category = o.by_category;
    po.leave_out_dataset = leave_out_dataset;
    MetricOptions mo = o.metrics;
    if (mo.points == 0) mo.points = n;
    const pipeline::ProgressOptions progress{o.progress, 10.0, "shapes", "eval: " + label};
    constexpr std::size_t kChunk = 64;
    std::atomic<std::size_t> done{0};
    pipeline::ProgressDisplay display(records.size(), progress, done);
    for (std::size_t c0 = 0; c0 < records.size(); c0 += kChunk) {
        const std::size_t c1 = std::min(records.size(), c0 + kChunk);
        std::vector<const io::ShapeRecord*> ptrs;
        for (std::size_t i = c0; i < c1; ++i) ptrs.push_back(&records[i]);
        std::vector<ShapePrediction> pred = model.predict(ptrs, po);
        if (o.refine.any())
            for (std::size_t b = 0; b < ptrs.size(); ++b)
                for (std::vector<io::PoseMatrix>& layers : pred[b].poses)
                    layers.back() = pipeline::refine_poses(*ptrs[b], layers.back(), o.refine);
        const ChunkScores c = score_chunk(ptrs, pred, o.samples, mo, n);
        for (std::size_t b = 0; b < ptrs.size(); ++b)
            add_shape(res, *ptrs[b], c0 + b, pred[b], c, b, o.samples, candidates, mo, n);
        done = c1;
    }
    display.stop();
    if (with_inprocess && model.has_inprocess_decoder())
        evaluate_inprocess(res, model, records, po, mo, n, progress);
    return res;
}

std::string safe_file_name(const std::string& id) {
    std::string s;
    for (char c : id)
        s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
    return s;
}

std::vector<io::ShapeRecord> read_split(const EvalOptions& o) {
    const io::DatasetReader reader(o.data);
    std::vector<std::size_t> idx;
    if (o.split == "all")
        for (std::size_t i = 0; i < reader.manifest().shapes.size(); ++i) idx.push_back(i);
    else
        idx = reader.indices(o.split);
    if (o.max_shapes > 0 && idx.size() > o.max_shapes) idx.resize(o.max_shapes);
    if (idx.empty())
        throw Error(ErrorKind::usage, o.data + ": no shapes in split '" + o.split + "'");
    std::vector<io::ShapeRecord> records;
    for (std::size_t i : idx) records.push_back(reader.read(i));
    if (o.shuffle_parts >= 0)
        for (io::ShapeRecord& r : records) {
            std::vector<std::size_t> order(r.part_count());
            std::iota(order.begin(), order.end(), std::size_t(0));
            // FNV-1a, not std::hash: the same order with every standard library.
            std::mt19937_64 rng(std::uint64_t(o.shuffle_parts) ^ io::fnv1a_64(r.shape_id));
            for (std::size_t k = order.size(); k > 1; --k)
                std::swap(order[k - 1], order[rng() % k]);
            r = io::permute_parts(r, order);
        }
    return records;
}

}  // namespace

io::PointMatrix posed_points(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                             int points) {
    const Eigen::Index n = points > 0 ? points : Eigen::Index(record.points_per_part());
    io::PointMatrix out(Eigen::Index(record.part_count()) * n, 3);
    for (std::size_t i = 0; i < record.part_count(); ++i) {
        const Eigen::Matrix4d m = pipeline::pose_to_matrix(poses.row(Eigen::Index(i)));
        const Eigen::Matrix3f r = m.topLeftCorner<3, 3>().cast<float>();
        const Eigen::RowVector3f t = m.topRightCorner<3, 1>().cast<float>().transpose();
        out.middleRows(Eigen::Index(i) * n, n) =
            (record.points[i].topRows(n) * r.transpose()).rowwise() + t;
    }
    return out;
}

double dgl_shape_chamfer(const io::PointMatrix& pred, const io::PointMatrix& truth, int max_parts,
                         int n) {
    torch::NoGradGuard no_grad;
    // Padded slots are points at the origin in both shapes: they match each other at distance 0
    // and attract real points that are closer to the origin than to the other shape.
    const torch::Tensor origin = torch::zeros({1, 3});
    const torch::Tensor a = to_tensor(pred), b = to_tensor(truth);
    const double sum =
        nearest_sum(a, torch::cat({b, origin})) + nearest_sum(b, torch::cat({a, origin}));
    return sum / (double(std::max(max_parts, 1)) * double(std::max(n, 1)));
}

namespace {

void add_ablation_tables(pipeline::EvalReport& report, const std::vector<io::ShapeRecord>& records,
                         const EvalOptions& o) {
    const std::string k = std::to_string(o.samples);
    std::vector<fs::path> runs;
    for (const auto& e : fs::directory_iterator(o.model))
        if (e.is_directory() && fs::exists(e.path() / "model.json")) runs.push_back(e.path());
    std::sort(runs.begin(), runs.end());
    if (runs.empty())
        throw Error(ErrorKind::input,
                    o.model + ": --ablation: no run folders with a model.json inside");
    pipeline::MetricTable best{
        "Ablation: Min-of-" + k + ", best per metric", "One row per run folder.", {}};
    pipeline::MetricTable zero{"Ablation: zero noise", "Sample 0 (zero noise) of each run.", {}};
    for (const fs::path& run : runs) {
        const std::shared_ptr<const Predictor> m = load_predictor(run.string());
        const ModelResults r =
            evaluate_model(*m, records, o, false, nullptr, run.filename().string() + ": ");
        const std::string name =
            dynamic_cast<const RetrievalPredictor*>(m.get())
                ? fmt::format("{} (template retrieval)", run.filename().string())
                : fmt::format("{} (encoding {}, {} layers)", run.filename().string(),
                              to_string(m->config().encoding), m->config().layers);
        best.rows.push_back(make_row(name, r.best_per_metric.at("")));
        zero.rows.push_back(make_row(name, r.zero_noise.at("")));
        spdlog::info("eval: {}: PA {:.2f}%", name, 100 * best.rows.back().pa);
    }
    report.tables = {best, zero};
}

void add_result_tables(pipeline::EvalReport& report, const ModelResults& r, int samples) {
    const std::string k = std::to_string(samples);
    report.tables.push_back(make_table("Min-of-" + k + ", best sample per metric",
                                       "As the reference: min SCD, max PA and max CA over the " +
                                           k + " samples, each chosen separately.",
                                       r.best_per_metric));
    report.tables.push_back(
        make_table("Min-of-" + k + ", one sample per shape by SCD",
                   "As the paper's matching distance: the sample with the smallest SCD, "
                   "all metrics of that sample.",
                   r.by_scd));
    report.tables.push_back(
        make_table("Zero noise (single sample)", "Sample 0, noise set to zero.", r.zero_noise));
    report.tables.push_back(
        make_table("Zero noise, predicted rotations with the true translations",
                   "A diagnostic: what sample 0 would score if only its translations were "
                   "replaced by the truth (its rotation errors alone).",
                   r.rotation_only));
    report.tables.push_back(
        make_table("Zero noise, true rotations with the predicted translations",
                   "A diagnostic: sample 0's translations with the true rotations (its "
                   "translation errors alone).",
                   r.translation_only));
    if (!r.by_rule.empty() && samples > 1) {
        const pipeline::SelectionRule def = pipeline::SelectionOptions{}.rule;
        report.tables.push_back(make_table("Min-of-" + k + ", selected without ground truth",
                                           "The sample `partasm assemble --samples " + k +
                                               "` keeps with its default rule (--select " +
                                               pipeline::to_string(def) +
                                               ", docs/assembly.md), scored against the truth.",
                                           r.by_rule.at(def)));
        pipeline::MetricTable rules{"Min-of-" + k + ", selection rules compared", "", {}};
        rules.rows.push_back(make_row("zero noise (sample 0)", r.zero_noise.at("")));
        std::string note =
            "Every shape of the split; the sample each `--select` rule keeps. PA minus the "
            "zero-noise "
            "sample's PA, with a 95 % paired bootstrap interval over shapes (2000 resamples):";
        for (const pipeline::SelectionRule rule : pipeline::all_selection_rules()) {
            rules.rows.push_back(make_row(std::string("--select ") + pipeline::to_string(rule),
                                          r.by_rule.at(rule).at("")));
            const PaDelta d = bootstrap_pa_delta(r.rule_gain.at(rule));
            note += fmt::format(" {} {:+.2f} [{:+.2f}, {:+.2f}] points ({} of {} shapes changed);",
                                pipeline::to_string(rule), 100 * d.mean, 100 * d.low, 100 * d.high,
                                r.rule_changed.at(rule), r.rule_gain.at(rule).size());
        }
        note.back() = '.';
        rules.note = note;
        report.tables.push_back(rules);
    }
    if (!r.inprocess.empty())
        report.tables.push_back(make_table(
            "In-process (paper Eq. 12)",
            std::string("Each part removed in turn and placed by the decoder among the others' "
                        "true poses; "
                        "that part's metrics, averaged over the parts.") +
                (r.inprocess_skipped
                     ? fmt::format(" {} one-part shape(s) left out: nothing to place among.",
                                   r.inprocess_skipped)
                     : std::string()),
            r.inprocess));
}

// The best and worst shapes by SCD, each drawn truth beside prediction, into report_dir/thumbs.
void add_galleries(pipeline::EvalReport& report, const std::vector<io::ShapeRecord>& records,
                   const ModelResults& r, const EvalOptions& o) {
    std::vector<ShapeOutcome> sorted = r.outcomes;
    std::stable_sort(
        sorted.begin(), sorted.end(),
        [](const ShapeOutcome& a, const ShapeOutcome& b) { return a.score.scd < b.score.scd; });
    const std::size_t g = std::min<std::size_t>(std::size_t(o.gallery), sorted.size());
    try {
        pipeline::Renderer renderer;
        pipeline::RenderOptions ro;
        ro.width = 512;
        ro.height = 256;
        fs::create_directories(fs::path(o.report_dir) / "thumbs");
        auto gallery = [&](const std::string& title, std::vector<ShapeOutcome> list) {
            pipeline::GallerySection sec{title, {}};
            for (const ShapeOutcome& s : list) {
                const io::ShapeRecord& rec = records[s.index];
                const std::string file = "thumbs/" + safe_file_name(rec.shape_id) + ".png";
                io::write_png(pipeline::render_truth_beside_prediction(renderer, rec, s.poses, ro),
                              (fs::path(o.report_dir) / file).string());
                sec.shapes.push_back(
                    {rec.shape_id, rec.category, s.score.scd, s.score.part_accuracy(),
                     s.score.contacts ? double(s.score.contacts_correct) / s.score.contacts : 0.0,
                     file});
            }
            report.galleries.push_back(sec);
        };
        // Disjoint on small splits (the worst take what the best leave), each worst first.
        const std::size_t w = std::min(g, sorted.size() - g);
        gallery("Best", std::vector<ShapeOutcome>(sorted.begin(), sorted.begin() + long(g)));
        gallery("Worst", std::vector<ShapeOutcome>(sorted.rbegin(), sorted.rbegin() + long(w)));
    } catch (const Error& e) {
        spdlog::warn("eval: no thumbnails: {}", e.what());
    }
}

// The manifest hash that leaves each shape's own template out (EvalOptions::leave_one_out):
// only for a template library that holds shapes of the evaluated data set.
std::string left_out_dataset(const Predictor& model, const EvalOptions& o) {
    const auto* retrieval = dynamic_cast<const RetrievalPredictor*>(&model);
    if (retrieval == nullptr)
        throw Error(ErrorKind::usage,
                    fmt::format("eval: --leave-one-out needs a template library; {} is a network",
                                o.model));
    const std::string sha = io::sha256_files({(fs::path(o.data) / "manifest.json").string()});
    if (!retrieval->library().holds_dataset(sha))
        throw Error(ErrorKind::usage,
                    fmt::format("eval: --leave-one-out: the template library {} holds no shape of "
                                "{} (its model.json's dataset sources name other data sets)",
                                o.model, o.data));
    return sha;
}

}  // namespace

pipeline::EvalReport evaluate(const EvalOptions& o) {
    if (o.samples < 1) throw Error(ErrorKind::usage, "eval: --samples must be at least 1");
    const std::vector<io::ShapeRecord> records = read_split(o);
    pipeline::EvalReport report;
    report.model = o.model;
    report.data = o.data;
    report.split = o.split;
    report.samples = o.samples;
    report.by_category = o.by_category;
    report.leave_one_out = o.leave_one_out;
    if (o.ablation && o.leave_one_out)
        throw Error(ErrorKind::usage,
                    "eval: --leave-one-out evaluates a template library, not a folder of runs "
                    "(--ablation)");
    if (o.ablation) {
        add_ablation_tables(report, records, o);
    } else {
        const std::shared_ptr<const Predictor> m = load_predictor(o.model);
        const std::string leave_out = o.leave_one_out ? left_out_dataset(*m, o) : std::string();
        std::ostringstream candidates;
        const ModelResults r =
            evaluate_model(*m, records, o, o.inprocess,
                           o.candidates_file.empty() ? nullptr : &candidates, "", leave_out);
        if (!o.candidates_file.empty()) {
            io::write_file_atomic(o.candidates_file, candidates.str());
            spdlog::info("eval: wrote {}", o.candidates_file);
        }
        add_result_tables(report, r, o.samples);
        for (const ShapeOutcome& s : r.outcomes) {
            const io::ShapeRecord& rec = records[s.index];
            report.shapes.push_back(
                {rec.shape_id, rec.category, int(rec.part_count()), s.sample, s.score.scd,
                 s.score.part_accuracy(),
                 s.score.contacts ? double(s.score.contacts_correct) / s.score.contacts : 0.0,
                 s.score.contacts,
                 std::vector<double>(s.score.part_chamfer.begin(), s.score.part_chamfer.end()),
                 s.part_cd_rotations, s.part_cd_translations, s.source});
        }
        if (!o.report_dir.empty() && o.gallery > 0) add_galleries(report, records, r, o);
    }
    if (!o.report_dir.empty()) pipeline::write_eval_report(report, o.report_dir);
    return report;
}

}  // namespace partasm::model
