#!/usr/bin/env bash
# The real benchmark (docs/dataset.md, "The real benchmark"): the test split of the Sweet Home 3D
# furniture corpus plus the multi-part furniture of ../shared/data/real, each
#   1. preprocessed into one data set (truth = the model as published) and evaluated with
#      `partasm eval --data-split all`, once with one zero-noise sample and once Min-of-N,
#   2. scrambled into a kit (`partasm scramble`) and assembled (`partasm assemble`), as a user
#      would, for a contact sheet (original | assembled).
# It prints PA / CA / SCD per category and per source, single sample and Min-of-N (and, for a
# template library, the single sample per match: kits alike / unlike every template). Keep the
# output format stable: the model issue is judged on it.
#
#   scripts/real-bench.sh [BUILD_DIR] [OUT_DIR]        (make real-bench MODEL=...)
#
# Environment: MODEL [the bundled default], FURNITURE [/usr/share/sweethome3d/furniture],
# CORPUS [OUT_DIR/corpus: preprocessed here from FURNITURE when it has no manifest.json],
# SHARED [../shared], SAMPLES [10], SEED [7], MAX_PARTS [20], SHEET [40: shapes on the sheet],
# REFINE [what `partasm assemble` refines by default: snap,symmetry for a network, none for a
# template library (the bundled default); "none" for a network's poses as they are] (eval
# --refine-steps and assemble --refine-steps alike), BY_CATEGORY [empty; 1: `eval --by-category`,
# each shape matched only against the library's templates of its own category, as the paper's
# per-category models are evaluated; the sheet's kits are assembled without it].
# Output in OUT_DIR [work/real-bench]: bench.txt (the tables, also printed), bench.json,
# report.html (tables + sheet), sheet.png, eval-1/ and eval-N/ (partasm eval reports), kits/,
# assembled/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
out="${2:-$root/work/real-bench}"
partasm="$build/partasm"
furniture="${FURNITURE:-/usr/share/sweethome3d/furniture}"
corpus="${CORPUS:-$out/corpus}"
shared="${SHARED:-$root/../shared}"
samples="${SAMPLES:-10}"
seed="${SEED:-7}"
max_parts="${MAX_PARTS:-20}"
model_json="${MODEL:-$root/assets/models/default}"
[[ -d "$model_json" ]] && model_json="$model_json/model.json"
if [[ -n "${REFINE:-}" ]]; then
  refine="$REFINE"
elif grep -q '"format": *"partasm-templates"' "$model_json" 2>/dev/null; then
  refine=none
else
  refine=snap,symmetry
fi
sheet_max="${SHEET:-40}"
model=()
[[ -n "${MODEL:-}" ]] && model=(--model "$MODEL")
by_category=()
[[ -n "${BY_CATEGORY:-}" ]] && by_category=(--by-category)
[[ -x "$partasm" ]] || { echo "real-bench: $partasm not built (run make build)" >&2; exit 1; }
[[ -d "$furniture" ]] || { echo "real-bench: $furniture not found (scripts/install-deps.sh --data)" >&2; exit 1; }
mkdir -p "$out/kits" "$out/assembled"

# 1. The corpus (all libraries; the split is fixed by entry id, docs/dataset.md). One of an older
# shard layout (manifest "version" other than 2) cannot be read: say so rather than fail later.
if [[ -f "$corpus/manifest.json" ]] && ! grep -Eq '^  "version": 2,?$' "$corpus/manifest.json"; then
  echo "real-bench: $corpus has an older shard layout: delete it (it is made again) or re-run partasm preprocess" >&2
  exit 2
fi
if [[ ! -f "$corpus/manifest.json" ]]; then
  "$partasm" -q preprocess "$furniture" --out-dir "$corpus" --seed "$seed" --max-parts "$max_parts" --progress none || true
fi

# 2. The benchmark inputs: corpus test entries (LIB.sh3f#N) and the real multi-part models.
list="$out/inputs.txt"
# The real models' category: the words of their path (camelCase split), matched in the order of
# the corpus table (docs/dataset.md, "Categories"); "other" when none matches.
python3 - "$corpus/manifest.json" "$shared/data/real/index.json" "$max_parts" > "$list" <<'PY'
import json, os, re, sys
manifest, index, max_parts = sys.argv[1], sys.argv[2], int(sys.argv[3])
RULES = [("sofa", ["sofa", "couch"]), ("lamp", ["lamp", "chandelier"]),
         ("storage", ["cabinet", "bookcase", "closet", "drawer", "nightstand", "shelf", "shelves", "wardrobe",
                      "dresser"]),
         ("bed", ["bed", "crib"]), ("chair", ["chair", "armchair", "stool", "seat"]), ("table", ["table", "desk"])]
def category(path):
    stem = os.path.splitext(path)[0]
    words = [w.lower() for w in re.findall(r"[A-Z]?[a-z]+|[A-Z]+(?![a-z])", stem)]
    joined = "".join(words)
    for cat, keys in RULES:
        if any(k in words for k in keys) or ("nightstand" in keys and "nightstand" in joined):
            return cat
    return "other"
for s in json.load(open(manifest))["shapes"]:
    if s["split"] == "test":
        print(f'{s["source"]}\t{s["category"]}')
if os.path.exists(index):
    real = os.path.dirname(index)
    for m in json.load(open(index))["models"]:
        if 2 <= m["parts_by_node"] <= max_parts:
            print(f'{os.path.join(real, m["path"])}\t{category(m["path"])}')
PY
rm -rf "$out/data"
"$partasm" -q preprocess "$list" --out-dir "$out/data" --seed "$seed" --max-parts "$max_parts" --progress none || true
"$partasm" -q eval "${model[@]}" --data "$out/data" --data-split all --samples 1 --seed "$seed" --gallery 0 \
  --refine-steps "$refine" "${by_category[@]}" --report-dir "$out/eval-1" > /dev/null
"$partasm" -q eval "${model[@]}" --data "$out/data" --data-split all --samples "$samples" --seed "$seed" --gallery 6 \
  --refine-steps "$refine" "${by_category[@]}" --report-dir "$out/eval-N" > /dev/null

# 3. Kits, assembled with the model, for the contact sheet (the first SHEET shapes).
status="$out/assemble.tsv"
: > "$status"
sheet=()
n=0
while IFS=$'\t' read -r src _; do
  [[ -z "$src" ]] && continue
  (( n++ < sheet_max )) || break
  name="$(basename "$src" | tr '/ #' '___')"
  name="${name%.*}_$n"
  kit="$out/kits/$name.glb"
  res="$out/assembled/$name"
  if err=$("$partasm" -q scramble "$src" -o "$kit" --seed "$seed" 2>&1) &&
     err=$("$partasm" -q assemble "$kit" "${model[@]}" -o "$res.glb" --seed "$seed" --refine-steps "$refine" 2>&1); then
    printf '%s\tok\t\n' "$src" >> "$status"
    sheet+=("$src" "$res.glb")
  else
    printf '%s\tfailed\t%s\n' "$src" "$(echo "$err" | tail -1 | tr '\t' ' ')" >> "$status"
  fi
done < <(python3 -c 'import json,sys; [print(s["source"]) for s in json.load(open(sys.argv[1]))["shapes"]]' "$out/data/manifest.json")
((${#sheet[@]})) && "$partasm" -q render "${sheet[@]}" -o "$out/sheet.png" --columns 8 --size 160

# 4. The tables: per category and per source, single sample and Min-of-N.
python3 - "$out" "$samples" "$shared/data/real/index.json" "${MODEL:-bundled default}" "$refine" "${BY_CATEGORY:-}" <<'PY' | tee "$out/bench.txt"
import json, os, sys, html
out, samples, index, model, refine = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
by_category = "; by category" if sys.argv[6] else ""
manifest = json.load(open(os.path.join(out, "data", "manifest.json")))
real_source = {}
if os.path.exists(index):
    real = os.path.dirname(index)
    for m in json.load(open(index))["models"]:
        real_source[os.path.abspath(os.path.join(real, m["path"]))] = m["source"]
source_of = {}
for s in manifest["shapes"]:
    a = s.get("attribution")
    if a:
        source_of[s["id"]] = "sh3f:" + a["library"].rsplit(".", 1)[0]
    else:
        source_of[s["id"]] = "real:" + real_source.get(os.path.abspath(s["source"]), "other")
runs = {"single": json.load(open(os.path.join(out, "eval-1", "report.json")))["shapes"],
        f"min-of-{samples}": json.load(open(os.path.join(out, f"eval-N", "report.json")))["shapes"]}
def table(rows, key):
    groups = {}
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    lines = []
    for g in sorted(groups) + ["all"]:
        rs = rows if g == "all" else groups[g]
        if not rs:
            continue
        pa = sum(r["pa"] for r in rs) / len(rs)
        cont = [r for r in rs if r["contacts"]]
        ca = sum(r["ca"] for r in cont) / len(cont) if cont else None  # no contacts: no CA
        scd = sum(r["scd"] for r in rs) / len(rs)
        lines.append((g, len(rs), pa, ca, scd))
    return lines
result = {"model": model, "refine": refine, "samples": samples, "shapes": len(manifest["shapes"]),
          "failed": manifest["counts"]["failed"], "tables": {}}
print(f"real-bench: model {model}; refinement {refine}{by_category}; {len(manifest['shapes'])} shapes ({manifest['counts']['failed']} inputs failed, "
      f"see data/failures.jsonl); PA, CA in %, SCD x1e3, mean over shapes")
# A template library's rows say whether the kit was unlike every template ("unlike": assemble
# warns): the single run grouped by it too.
def match(r):
    t = r.get("template")
    return "-" if t is None else "unlike" if t.get("unlike") else "alike"
for run, rows in runs.items():
    groupings = [("category", lambda r: r["category"] or "-"), ("source", lambda r: source_of.get(r["shape_id"], "?"))]
    if run == "single" and any("template" in r for r in rows):
        groupings.append(("match", match))
    for by, key in groupings:
        t = table(rows, key)
        result["tables"][f"{run} by {by}"] = [dict(zip(("group", "shapes", "pa", "ca", "scd"), x)) for x in t]
        print(f"\n{run} by {by}")
        print(f"{'group':<24} {'shapes':>6} {'PA':>6} {'CA':>6} {'SCD':>7}")
        for g, n, pa, ca, scd in t:
            cas = f"{100*ca:>6.1f}" if ca is not None else f"{'-':>6}"
            print(f"{g:<24} {n:>6} {100*pa:>6.1f} {cas} {1e3*scd:>7.2f}")
json.dump(result, open(os.path.join(out, "bench.json"), "w"), indent=1)
with open(os.path.join(out, "report.html"), "w") as f:
    f.write("<!doctype html><meta charset=utf-8><title>partasm real benchmark</title>"
            f"<h1>Real benchmark: {html.escape(model)}</h1>")
    for name, rows in result["tables"].items():
        f.write(f"<h2>{html.escape(name)}</h2><table border=1 cellpadding=3><tr><th>group<th>shapes<th>PA %<th>CA %<th>SCD x1e3")
        for r in rows:
            ca = "-" if r["ca"] is None else f"{100*r['ca']:.1f}"
            f.write(f"<tr><td>{html.escape(r['group'])}<td>{r['shapes']}<td>{100*r['pa']:.1f}<td>{ca}<td>{1e3*r['scd']:.2f}")
        f.write("</table>")
    f.write("<h2>Original | assembled</h2><img src=sheet.png>"
            f"<p><a href=eval-N/report.html>partasm eval report, Min-of-{samples}</a>")
PY
echo "real-bench: $out/bench.txt, $out/report.html, $out/sheet.png" >&2
