#!/usr/bin/env bash
# The include rules of docs/architecture.md ("Folders, libraries and what may include what"),
# checked on the sources: a library's files include only the libraries below it.
#   check_includes.sh SOURCE_DIR
set -euo pipefail
cd "$1"
status=0

# forbid FOLDER PATTERN WHY: no file directly in FOLDER (not its subfolders) includes a header
# matching PATTERN.
forbid() {
    local folder=$1 pattern=$2 why=$3 hits
    hits=$(find "$folder" -maxdepth 1 \( -name '*.h' -o -name '*.cpp' \) -print0 |
           xargs -0 grep -nE "^#include [<\"]($pattern)" || true)
    if [[ -n "$hits" ]]; then
        echo "layering: $folder may not include $pattern ($why):"
        echo "$hits"
        status=1
    fi
}

forbid io 'pipeline/|model/|cli/' "io is the bottom layer"
forbid pipeline 'pipeline/[a-z_]+/|model/|cli/' "pipeline_core holds only what every pipeline library needs"
forbid pipeline/geometry 'pipeline/(render|batch|assembly|report|synth)/|model/|cli/' "geometry sits on pipeline_core and io"
forbid pipeline/render 'pipeline/(geometry|batch|assembly|report|synth)/|model/|cli/' "render needs only io"
forbid pipeline/batch 'pipeline/(render|assembly|report|synth)/|model/|cli/' "batch sits on geometry"
forbid pipeline/assembly 'pipeline/(report|synth)/|model/|cli/' "assembly is below report and model"
forbid pipeline/report 'pipeline/synth/|model/|cli/' "report is the top of pipeline"
forbid pipeline/synth 'pipeline/(geometry|render|batch|assembly|report)/|model/|cli/' "synth needs only pipeline_core and io"
forbid model/engine 'torch/|ATen/|c10/|model/train/|cli/' "the engine is torch-free"
forbid model/train 'cli/' "cli is the top layer"
exit $status
