// The `partasm assemble --report` file: schema "partasm.assembly/1" (docs/assembly.md).
//
//   {"schema": "partasm.assembly/1", "model": "...",
//    "template": {"id": "chair_0042", "category": "chair", "cost": 0.41, "unlike": false},
//                (a template library)
//    "parts": [{"name": "leg_0", "matrix": [[4 x 4, row-major]], "class": 0}, ...],
//    "selection": {"rule": "symmetry", "chosen": 0, "candidates": [{..., "template": {...}},
//                  ...]},   (--samples K > 1; "template" per candidate with a template library)
//    "refine": {"steps": "snap,contact,symmetry,floor", "snapped": 3, "contacts_closed": 1,
//               "symmetrized": 2, "aligned": 4, "floored": 4, "before": {...}, "after": {...}},
//               (--refine)
//    "timings_ms": {"import": 3.1, ...}}
//
// `matrix` maps the part's coordinates as given in the kit (the kit's scene frame, file units)
// to assembled coordinates (file units, +Y up); `class` is the part's equivalence class id.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace partasm::io {

inline constexpr const char* kAssemblyReportSchema = "partasm.assembly/1";

/// Where a candidate's poses came from when a template library made them: the template whose
/// poses it lent (model/engine/template_library.h, docs/assembly.md "The report").
struct TemplateSource {
    std::string id;        ///< the template's shape id, as in the library's model.json
    std::string category;  ///< its category ("" when it has none)
    double cost = 0.0;     ///< its match cost against the kit (lower: more alike)
    /// The kit's cheapest template costs the library's `unlike_cost` per kit part or more: the kit
    /// is unlike every template it holds, and its result likely wrong (docs/model.md "Template
    /// retrieval"). A property of the kit: the same for every candidate.
    bool unlike = false;
};

struct AssemblyReport {
    struct Part {
        std::string name;
        Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();  ///< kit scene frame -> assembled
        int class_id = 0;                                      ///< equivalence class
    };
    /// How one of several candidates was kept (`--samples K > 1`; docs/assembly.md "Choosing a
    /// sample"): each candidate's scores, as pipeline/assembly/score.h computes them.
    struct Candidate {
        int penetrating_pairs = 0, contact_pairs = 0, components = 0;
        double asymmetry = 0.0, agreement = 0.0;
        /// The gaps between parts and the deepest penetration (normalized units); reports
        /// written before 2026-12-24 lack them, and they read as 0.
        double mean_gap = 0.0, max_gap = 0.0, max_penetration = 0.0;
        /// The template this candidate copied (a template library: candidate k is the k-th most
        /// alike), the candidate's "template" key; none otherwise, and never in "refine".
        std::optional<TemplateSource> source;
    };
    struct Selection {
        std::string rule;  ///< the --select rule
        int chosen = 0;    ///< index into candidates (0: the zero-noise one)
        std::vector<Candidate> candidates;
    };
    /// What the refinement (pipeline/assembly/refine.h) did, with the chosen candidate's scores
    /// before and after it (penetrating_pairs, contact_pairs, components, asymmetry, the gaps and
    /// the deepest penetration; agreement 0).
    struct Refine {
        std::string steps;  ///< the steps that ran; empty: no refinement (no "refine" key)
        int snapped = 0, contacts_closed = 0, symmetrized = 0, aligned = 0, floored = 0;
        Candidate before, after;
    };
    std::string model;  ///< which pose provider made it (model path, "poses:<file>")
    /// The template the kept candidate copied (a template library); none for a network or known
    /// poses (no "template" key).
    std::optional<TemplateSource> source;
    std::vector<Part> parts;
    /// Empty candidates (a single sample): no "selection" key. Deterministic, but
    /// diff_assembly_reports compares the parts only.
    Selection selection;
    Refine refine;
    /// Wall-clock milliseconds per stage, in the order the stages ran. Not deterministic:
    /// comparisons (diff_assembly_reports) ignore it.
    std::vector<std::pair<std::string, double>> timings_ms;
};

/// The report as JSON text (2-space indent, keys in schema order, trailing newline).
std::string assembly_report_json(const AssemblyReport& report);

/// Writes the report atomically. Throws Error(output) naming the path.
void write_assembly_report(const AssemblyReport& report, const std::string& path);  // "-": stdout

/// Parses a report. Throws Error(format) "<what>: ..." when the text is not JSON, the schema is
/// not partasm.assembly/1, or a field is missing or of the wrong shape (matrix not 4 x 4 finite
/// numbers, a repeated part name).
AssemblyReport parse_assembly_report(const std::string& text, const std::string& what = "report");

/// Reads and parses a report file. Throws Error(input) when unreadable, Error(format) as above.
AssemblyReport read_assembly_report(const std::string& path);

}  // namespace partasm::io
