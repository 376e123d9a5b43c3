#!/usr/bin/env bash
# The CDSFusion Tables 6-7 analogue (workflow/scripts/paper_tables.py) from constructed run.json
# files of segment, fuse_tsdf and semantic_map's three modes (workflow/rules/semantic_map.smk): each
# column is the per-frame figure its run.json gives, beside the paper's room / office seconds.
# Exit 77 (skip) without python3's yaml.
# Usage: semantic_table.sh SOURCE_DIR SCRATCH_DIR
set -euo pipefail
src="$1" scratch="$2"
python3 -c 'import yaml' 2>/dev/null || { echo "SKIP: python3-yaml is not installed"; exit 77; }
rm -rf "$scratch" && mkdir -p "$scratch/study/compare"
study="$scratch/study" sem="$scratch/study/semantic/handheld_s1"
cat >"$study/compare/compare_table.json" <<'JSON'
{"title": "eval_ate --compare", "columns": ["method", "sequence", "ate_rmse_m", "completion_poses"],
 "rows": [{"method": "VO@1", "sequence": "handheld_s1", "ate_rmse_m": 0.0123, "completion_poses": 1.0}]}
JSON
mkdir -p "$sem/segment" "$sem/fuse" "$sem/sequential" "$sem/pipelined" "$sem/keyframes"
echo '{"timings": {"frame_total": {"count": 30, "mean_ms": 100.0}}}' >"$sem/segment/run.json"
echo '{"results": {"frames_fused": 30}, "timings": {"total_s": 1.5}}' >"$sem/fuse/run.json"
run() {  # run MODE FUSED SEGMENTED S_PER_FRAME S_PER_KEYFRAME CPU_S
  echo "{\"command_line\": \"semantic_map $1\", \"results\": {\"frames_fused\": $2, \"frames_segmented\": $3,
        \"s_per_frame\": $4, \"s_per_keyframe\": $5, \"cpu_s\": $6}}" >"$sem/$1/run.json"
}
run sequential 30 30 0.15 0.15 4.4
run pipelined 30 30 0.11 0.11 5.4
run keyframes 150 30 0.06 0.3 12.0
python3 "$src/workflow/scripts/paper_tables.py" cdsfusion --out_root "$study" --semantic_enabled True \
  --reference "$src/workflow/paper/cdsfusion.yaml" --command "semantic_table.sh" >"$scratch/tables.log"
# segment 0.1 s, fuse 1.5 / 30, their sum, sequential, pipelined (CPU 5.4 / 30), keyframes per frame
# and per keyframe, the paper's room / office figures.
row="| handheld_s1 | 30 | 0.100 | 0.050 | 0.150 | 0.150 | 0.110 | 0.180 | 150 / 30 | 0.060 | 0.300 | 0.652 / 0.811 | 0.832 / 1.068 | 0.317 / 0.703 |"
grep -qF "$row" "$study/tables/cdsfusion_table6_7_semantic.md" ||
  { echo "FAIL: expected row $row"; cat "$study/tables/cdsfusion_table6_7_semantic.md"; exit 1; }
grep -qF 'semantic_map command: `semantic_map pipelined`' "$study/tables/cdsfusion.md" ||
  { echo "FAIL: the table does not name the semantic_map command"; cat "$study/tables/cdsfusion.md"; exit 1; }
echo "Tables 6-7 analogue from constructed runs: ok"
