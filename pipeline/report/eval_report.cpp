// The HTML report of `partasm eval`: tables, galleries of best and worst shapes.
#include "pipeline/report/eval_report.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/error.h"
#include "pipeline/assembly/kit.h"

namespace partasm::pipeline {

namespace {

std::string html_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&#39;"; break;
            default: out += c;
        }
    }
    return out;
}

// A table note as HTML: escaped, its Markdown `code` spans as <code> (the notes are written for
// report.md, where the backticks render).
std::string html_note(const std::string& s) {
    std::string out;
    bool in_code = false;
    for (char c : s) {
        if (c == '`') {
            out += in_code ? "</code>" : "<code>";
            in_code = !in_code;
        } else {
            out += html_escape(std::string(1, c));
        }
    }
    if (in_code) out += "</code>";
    return out;
}

std::string md_escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '|')
            out += "\\|";
        else
            out += c;
    }
    return out;
}

std::string pct(double v) { return fmt::format("{:.2f}", 100.0 * v); }
std::string scd3(double v) { return fmt::format("{:.4f}", v); }

}  // namespace

std::string eval_report_json(const EvalReport& r) {
    nlohmann::ordered_json j;
    j["schema"] = "partasm.eval/1";
    j["model"] = r.model;
    j["data"] = r.data;
    j["split"] = r.split;
    j["samples"] = r.samples;
    if (r.by_category) j["by_category"] = true;
    if (r.leave_one_out) j["leave_one_out"] = true;
    j["tables"] = nlohmann::ordered_json::array();
    for (const MetricTable& t : r.tables) {
        nlohmann::ordered_json rows = nlohmann::ordered_json::array();
        for (const MetricRow& m : t.rows)
            rows.push_back({{"name", m.name},
                            {"shapes", m.shapes},
                            {"parts", m.parts},
                            {"contacts", m.contacts},
                            {"scd", m.scd},
                            {"scd_dgl", m.scd_dgl},
                            {"pa", m.pa},
                            {"pa_per_shape", m.pa_per_shape},
                            {"ca", m.ca},
                            {"ca_sym", m.ca_sym}});
        j["tables"].push_back({{"title", t.title}, {"note", t.note}, {"rows", rows}});
    }
    j["galleries"] = nlohmann::ordered_json::array();
    for (const GallerySection& g : r.galleries) {
        nlohmann::ordered_json shapes = nlohmann::ordered_json::array();
        for (const GalleryShape& s : g.shapes)
            shapes.push_back({{"shape_id", s.shape_id},
                              {"category", s.category},
                              {"scd", s.scd},
                              {"pa", s.pa},
                              {"ca", s.ca},
                              {"image", s.image}});
        j["galleries"].push_back({{"title", g.title}, {"shapes", shapes}});
    }
    j["shapes"] = nlohmann::ordered_json::array();
    for (const ShapeRow& s : r.shapes) {
        nlohmann::ordered_json row = {{"shape_id", s.shape_id},
                                      {"category", s.category},
                                      {"parts", s.parts},
                                      {"sample", s.sample},
                                      {"scd", s.scd},
                                      {"pa", s.pa},
                                      {"ca", s.ca},
                                      {"contacts", s.contacts},
                                      {"part_cd", s.part_cd}};
        if (!s.part_cd_rotations.empty()) row["part_cd_rotations"] = s.part_cd_rotations;
        if (!s.part_cd_translations.empty()) row["part_cd_translations"] = s.part_cd_translations;
        if (s.source)
            row["template"] = {{"id", s.source->id},
                               {"category", s.source->category},
                               {"cost", s.source->cost},
                               {"unlike", s.source->unlike}};
        j["shapes"].push_back(std::move(row));
    }
    return j.dump(2) + "\n";
}

std::string eval_report_markdown(const EvalReport& r) {
    std::string md = fmt::format(
        "# partasm eval: {}\n\nData `{}`, split `{}`, {} noise sample{} per shape.\n"
        "SCD: squared-distance Chamfer averaged over the real parts (corrected) and the "
        "reference's 20-slot average (DGL); PA pooled over parts and averaged per shape; "
        "CA over ordered contact pairs (REFERENCE.md \"Metrics\").\n",
        md_escape(r.model), md_escape(r.data), md_escape(r.split), r.samples,
        r.samples == 1 ? "" : "s");
    if (r.by_category)
        md += "Each shape matched only against templates of its own category (`--by-category`).\n";
    if (r.leave_one_out)
        md += "Each shape's own template left out of the library (`--leave-one-out`).\n";
    for (const MetricTable& t : r.tables) {
        md += fmt::format("\n## {}\n\n", md_escape(t.title));
        if (!t.note.empty()) md += md_escape(t.note) + "\n\n";
        md +=
            "| | shapes | SCD | SCD (DGL) | PA % (pooled) | PA % (per shape) | CA % | CA sym % |\n"
            "|---|---:|---:|---:|---:|---:|---:|---:|\n";
        for (const MetricRow& m : t.rows)
            md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} |\n", md_escape(m.name),
                              m.shapes, scd3(m.scd), scd3(m.scd_dgl), pct(m.pa),
                              pct(m.pa_per_shape), pct(m.ca), pct(m.ca_sym));
    }
    for (const GallerySection& g : r.galleries) {
        md += fmt::format(
            "\n## {}\n\n| shape | category | SCD | PA % | CA % | truth / prediction |\n"
            "|---|---|---:|---:|---:|---|\n",
            md_escape(g.title));
        for (const GalleryShape& s : g.shapes)
            md += fmt::format("| {} | {} | {} | {} | {} | ![{}]({}) |\n", md_escape(s.shape_id),
                              md_escape(s.category), scd3(s.scd), pct(s.pa), pct(s.ca),
                              md_escape(s.shape_id), s.image);
    }
    return md;
}

std::string eval_report_html(const EvalReport& r) {
    std::string h =
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>partasm eval: " +
        html_escape(r.model) +
        "</title>\n<style>\n"
        "body{font-family:sans-serif;margin:2em;color:#222}\n"
        "table{border-collapse:collapse;margin:1em 0}\n"
        "th,td{border:1px solid #ccc;padding:4px 10px;text-align:right}\n"
        "th:first-child,td:first-child{text-align:left}\n"
        "th{background:#f2f2f2}\n"
        ".gallery{display:flex;flex-wrap:wrap;gap:12px}\n"
        "figure{margin:0;border:1px solid #ddd;padding:6px}\n"
        "figure img{display:block;width:384px;height:auto}\n"
        "figcaption{font-size:12px;margin-top:4px}\n"
        "</style></head>\n<body>\n";
    h += "<h1>partasm eval: " + html_escape(r.model) + "</h1>\n";
    h += fmt::format(
        "<p>Data <code>{}</code>, split <code>{}</code>, {} noise sample{} per shape. SCD is the "
        "squared-distance Chamfer averaged over the real parts (corrected) and over the "
        "reference's 20 padded slots (DGL); PA pooled over parts and averaged per shape; CA over "
        "ordered contact pairs.</p>\n",
        html_escape(r.data), html_escape(r.split), r.samples, r.samples == 1 ? "" : "s");
    if (r.by_category)
        h += "<p>Each shape matched only against templates of its own category "
             "(<code>--by-category</code>).</p>\n";
    if (r.leave_one_out)
        h += "<p>Each shape's own template left out of the library "
             "(<code>--leave-one-out</code>).</p>\n";
    for (const MetricTable& t : r.tables) {
        h += "<h2>" + html_escape(t.title) + "</h2>\n";
        if (!t.note.empty()) h += "<p>" + html_note(t.note) + "</p>\n";
        h += "<table class=\"metrics\"><thead><tr><th></th><th>shapes</th><th>SCD</th><th>SCD "
             "(DGL)</th>"
             "<th>PA % (pooled)</th><th>PA % (per shape)</th><th>CA %</th><th>CA sym "
             "%</th></tr></thead><tbody>\n";
        for (const MetricRow& m : t.rows)
            h += fmt::format(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</"
                "td><td>{}</td></tr>\n",
                html_escape(m.name), m.shapes, scd3(m.scd), scd3(m.scd_dgl), pct(m.pa),
                pct(m.pa_per_shape), pct(m.ca), pct(m.ca_sym));
        h += "</tbody></table>\n";
    }
    for (const GallerySection& g : r.galleries) {
        h += "<h2>" + html_escape(g.title) +
             " (truth left, prediction right)</h2>\n<div class=\"gallery\">\n";
        for (const GalleryShape& s : g.shapes)
            h += fmt::format(
                "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{} ({}) SCD {} PA {}% CA "
                "{}%</figcaption></figure>\n",
                html_escape(s.image), html_escape(s.shape_id), html_escape(s.shape_id),
                html_escape(s.category), scd3(s.scd), pct(s.pa), pct(s.ca));
        h += "</div>\n";
    }
    // For headless checks (tests/pipeline/report/eval_report_test.cpp): what actually rendered.
    h += "<script>\nwindow.addEventListener('load', () => {\n"
         "  const imgs = [...document.images];\n"
         "  document.body.dataset.imagesTotal = imgs.length;\n"
         "  document.body.dataset.imagesLoaded = imgs.filter(i => i.complete && i.naturalWidth > "
         "0).length;\n"
         "  document.body.dataset.tablesRendered = [...document.querySelectorAll('table')]"
         ".filter(t => t.offsetHeight > 0 && t.rows.length > 1).length;\n"
         "});\n</script>\n</body></html>\n";
    return h;
}

void write_eval_report(const EvalReport& report, const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error(ErrorKind::output, dir + ": cannot create folder: " + ec.message());
    const std::filesystem::path d(dir);
    io::write_file_atomic((d / "report.json").string(), eval_report_json(report));
    io::write_file_atomic((d / "report.md").string(), eval_report_markdown(report));
    io::write_file_atomic((d / "report.html").string(), eval_report_html(report));
}

io::Scene posed_cloud_scene(const io::ShapeRecord& record, const io::PoseMatrix& poses,
                            double point_radius, const Eigen::Vector3d& offset) {
    PARTASM_ASSERT(std::size_t(poses.rows()) == record.part_count(),
                   "posed_cloud_scene: one pose per part");
    static const int kOctahedron[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                          {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    io::Scene scene;
    scene.format = "points";
    scene.up_axis = io::UpAxis::y;
    for (std::size_t i = 0; i < record.part_count(); ++i) {
        const Eigen::Matrix4d m = pose_to_matrix(poses.row(Eigen::Index(i)));
        const io::PointMatrix& pts = record.points[i];
        io::Part part;
        part.name = record.part_names[i];
        part.mesh.positions.resize(pts.rows() * 6, 3);
        part.mesh.triangles.resize(pts.rows() * 8, 3);
        for (Eigen::Index k = 0; k < pts.rows(); ++k) {
            const Eigen::Vector3d c =
                m.topLeftCorner<3, 3>() * pts.row(k).cast<double>().transpose() +
                m.topRightCorner<3, 1>() + offset;
            for (int a = 0; a < 3; ++a)
                for (int s = 0; s < 2; ++s) {
                    Eigen::Vector3d v = c;
                    v[a] += s ? -point_radius : point_radius;
                    part.mesh.positions.row(k * 6 + a * 2 + s) = v.cast<float>().transpose();
                }
            for (int f = 0; f < 8; ++f)
                part.mesh.triangles.row(k * 8 + f) << std::uint32_t(k * 6 + kOctahedron[f][0]),
                    std::uint32_t(k * 6 + kOctahedron[f][1]),
                    std::uint32_t(k * 6 + kOctahedron[f][2]);
        }
        io::compute_vertex_normals(part.mesh);
        scene.parts.push_back(std::move(part));
    }
    return scene;
}

io::Image render_truth_beside_prediction(Renderer& renderer, const io::ShapeRecord& record,
                                         const io::PoseMatrix& predicted, RenderOptions options) {
    // Side by side in one scene so that both halves share the camera and the scale.
    const io::Scene truth = posed_cloud_scene(record, record.poses, 0.006);
    const double gap = 0.25 + io::world_bounds(truth).size().x();
    io::Scene both = truth;
    const io::Scene pred = posed_cloud_scene(record, predicted, 0.006, {gap, 0, 0});
    for (std::size_t i = 0; i < pred.parts.size(); ++i) {
        io::Part p = pred.parts[i];
        p.name += "#prediction";
        both.parts.push_back(std::move(p));
    }
    options.color = ColorMode::class_id;
    options.class_ids.clear();
    for (int side = 0; side < 2; ++side)
        for (std::size_t i = 0; i < record.part_count(); ++i) options.class_ids.push_back(int(i));
    options.view = View::front;
    return renderer.render(both, options);
}

}  // namespace partasm::pipeline
