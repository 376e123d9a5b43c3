#!/usr/bin/env bash
# The reproduction report end to end on a constructed study (no tool runs): paper_tables.py
# builds the CDSFusion tables from a two-row compare table and its run.json files, report.py
# writes the page, and headless Chromium (Debian's) loads it from file://: the tables are in the
# DOM and every picture decoded (data-images-loaded="n/n"); with one picture deleted the page
# says so (1/2). Exit 77 (skip) without python3's yaml, chromium or render_mesh_png.
# Usage: report_page.sh SOURCE_DIR BIN_DIR SCRATCH_DIR
set -euo pipefail
src="$1" bin="$2" scratch="$3"
python3 -c 'import yaml' 2>/dev/null || { echo "SKIP: python3-yaml is not installed"; exit 77; }
chromium=""
for c in /usr/bin/chromium /usr/bin/chromium-browser; do [[ -x "$c" ]] && chromium="$c" && break; done
[[ -n "$chromium" ]] || { echo "SKIP: chromium is not installed (Debian package chromium)"; exit 77; }
[[ -x "$bin/render_mesh_png" ]] || { echo "SKIP: $bin/render_mesh_png not built (benchmarks/fuse_tsdf, SEMSLAM_BUILD_BENCHMARKS=OFF)"; exit 77; }
rm -rf "$scratch" && mkdir -p "$scratch/root/study/compare" "$scratch/root/study/pictures"
study="$scratch/root/study"
cat >"$study/compare/compare_table.json" <<'JSON'
{"title": "eval_ate --compare", "columns": ["method", "sequence", "ate_rmse_m", "completion_poses"],
 "rows": [{"method": "VO@1", "sequence": "handheld_s1", "ate_rmse_m": 0.0123, "completion_poses": 1.0},
          {"method": "VO@1", "sequence": "handheld_s2", "ate_rmse_m": 0.0789, "completion_poses": 1.0}]}
JSON
for s in 1 2; do
  mkdir -p "$study/runs/VO/handheld_s$s/seed_1"
  echo "{\"results\": {\"frontend_ms\": {\"mean_ms\": $s.5}}}" >"$study/runs/VO/handheld_s$s/seed_1/run.json"
done
python3 "$src/workflow/scripts/paper_tables.py" cdsfusion --out_root "$study" \
  --reference "$src/workflow/paper/cdsfusion.yaml" --command "report_page.sh" >"$scratch/tables.log"
# Table 4: the median of 0.0123 and 0.0789; Table 2: one success of two (0.0789 >= 5 cm); front-end: median 2.0 ms.
grep -q "| handheld | 2 | 0.046 |" "$study/tables/cdsfusion.md" || { echo "FAIL: ATE median"; cat "$study/tables/cdsfusion.md"; exit 1; }
grep -q "| handheld | 2 | 1/2 |" "$study/tables/cdsfusion.md" || { echo "FAIL: success count"; exit 1; }
grep -q "| handheld | 2.000 |" "$study/tables/cdsfusion.md" || { echo "FAIL: front-end ms"; exit 1; }
grep -q "Tables 6-7 not produced" "$study/tables/cdsfusion.md" || { echo "FAIL: the missing semantic run is not said"; exit 1; }
# Two pictures rendered by the project's own rasterizer from a two-triangle PLY.
cat >"$scratch/quad.ply" <<'PLY'
ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
property uchar red
property uchar green
property uchar blue
element face 2
property list uchar int vertex_indices
end_header
0 0 0 255 0 0
1 0 0 0 255 0
1 1 0 0 0 255
0 1 0 255 255 0
3 0 1 2
3 0 2 3
PLY
"$bin/render_mesh_png" "$scratch/quad.ply" "$study/pictures/mesh_rgb.png" 160 120 >/dev/null
"$bin/render_mesh_png" "$scratch/quad.ply" "$study/pictures/mesh_top.png" 160 120 0 89 >/dev/null
python3 "$src/workflow/scripts/report.py" --root "$scratch/root" --out "$scratch/report" >"$scratch/report.log"
dom() {
  "$chromium" --headless --no-sandbox --disable-gpu --no-first-run --virtual-time-budget=3000 \
    --dump-dom "file://$scratch/report/index.html" 2>"$scratch/chromium.log"
}
dom >"$scratch/dom.html"
grep -q 'data-images-loaded="2/2"' "$scratch/dom.html" || { echo "FAIL: not every image loaded"; grep -o 'data-images-loaded="[^"]*"' "$scratch/dom.html"; exit 1; }
grep -q "CDSFusion Table 4 analogue" "$scratch/dom.html" || { echo "FAIL: the table is not on the page"; exit 1; }
grep -q '<td>0.046</td>' "$scratch/dom.html" || { echo "FAIL: the table's value is not on the page"; exit 1; }
rm "$study/pictures/mesh_top.png"
dom >"$scratch/dom_missing.html"
grep -q 'data-images-loaded="1/2"' "$scratch/dom_missing.html" || { echo "FAIL: a missing image was not noticed"; exit 1; }
echo "report page: tables, 2/2 images in headless chromium; a missing image is noticed: ok"
