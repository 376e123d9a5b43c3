#!/usr/bin/env bash
# The Snakemake workflow's job lists without running a job (snakemake -n): the CI study's config,
# a study of every rule (generated and folder sequences, a tool method and an imported one, two
# seeds), the same through the Slurm profile, and the paper studies' full matrices (scripts/reproduce.sh).
# Exit 77 (skip) without snakemake.
# Usage: dry_run.sh SOURCE_DIR BIN_DIR SCRATCH_DIR
set -euo pipefail
src="$1" bin="$2" scratch="$3"
command -v snakemake >/dev/null || { echo "SKIP: snakemake is not installed (scripts/deps.txt lists it)"; exit 77; }
rm -rf "$scratch" && mkdir -p "$scratch/folder_seq"
cd "$scratch"
echo "0 0 0 0 0 0 0 1" >"$scratch/imported.txt"
cat >"$scratch/study.yaml" <<YAML
bin: $bin
out: $scratch/out
sequences:
  gen: {generate: "--seed 3 --frames 10"}
  folder: {path: $scratch/folder_seq}
methods:
  vo: {tool: vio_run, args: "--imu off"}
  other: {tool: import, trajectories: {gen: $scratch/imported.txt, folder: $scratch/imported.txt}}
seeds: [1, 2]
baseline: $scratch/baseline.json
YAML
smk() { snakemake -s "$src/workflow/Snakefile" -n --quiet "$@"; }
check() {  # check NAME EXPECTED_COUNT LOG: the job count snakemake lists for a rule
  local n
  n="$(awk -v r="$1" '$1 == r {print $2; exit}' "$3")"
  [[ "$n" == "$2" ]] || { echo "FAIL: rule $1: $n jobs, expected $2"; cat "$3"; exit 1; }
}
smk --configfile "$src/workflow/config/ci.yaml" --config "bin=$bin" "out=$scratch/ci" >"$scratch/ci.log" 2>&1 ||
  { cat "$scratch/ci.log"; exit 1; }
check generate 2 "$scratch/ci.log"; check run_tool 4 "$scratch/ci.log"; check evaluate 4 "$scratch/ci.log"
check compare 1 "$scratch/ci.log"; check gate 1 "$scratch/ci.log"
# Its reconstruction and objects gates (one method on one sequence each), run before `gate`.
check fuse_reconstruction 1 "$scratch/ci.log"; check eval_reconstruction 1 "$scratch/ci.log"
check reconstruction_compare 1 "$scratch/ci.log"; check reconstruction_gate 1 "$scratch/ci.log"
check map_objects 1 "$scratch/ci.log"; check eval_objects 1 "$scratch/ci.log"
check objects_compare 1 "$scratch/ci.log"; check objects_gate 1 "$scratch/ci.log"
smk --configfile "$scratch/study.yaml" >"$scratch/study.log" 2>&1 || { cat "$scratch/study.log"; exit 1; }
# 1 generated sequence; vo: 2 sequences x 2 seeds; other: 2 imports; 4 evaluations.
check generate 1 "$scratch/study.log"; check run_tool 4 "$scratch/study.log"
check import_trajectory 2 "$scratch/study.log"; check evaluate 4 "$scratch/study.log"
smk --configfile "$scratch/study.yaml" --profile "$src/workflow/profiles/slurm" >"$scratch/slurm.log" 2>&1 ||
  { cat "$scratch/slurm.log"; exit 1; }
check run_tool 4 "$scratch/slurm.log"
# The paper studies' full matrices (scripts/reproduce.sh), with a models folder that has the
# segmentation model (its rules are in) and without (left out), and through the Slurm profile.
mkdir -p "$scratch/models/espnetv2_voc"
smk --configfile "$src/workflow/config/cdsfusion.yaml" --config "bin=$bin" "out=$scratch/cds" \
  "models_root=$scratch/models" >"$scratch/cds.log" 2>&1 || { cat "$scratch/cds.log"; exit 1; }
# 5 styles x 10 sequences + 3 dark-stretch styles x 10; VO, VIO and VIO + loop closure on each;
# one segment + fusion; one table.
check generate 80 "$scratch/cds.log"; check run_tool 240 "$scratch/cds.log"; check evaluate 240 "$scratch/cds.log"
check segment 1 "$scratch/cds.log"; check fuse_semantic 1 "$scratch/cds.log"; check paper_table 1 "$scratch/cds.log"
check semantic_pictures 1 "$scratch/cds.log"; check semantic_viewer 1 "$scratch/cds.log"
# semantic_map sequential, pipelined and keyframes-only (Tables 6-7).
check semantic_map_run 3 "$scratch/cds.log"
smk --configfile "$src/workflow/config/cdsfusion.yaml" --config "bin=$bin" "out=$scratch/cds2" \
  "models_root=$scratch/no_models" >"$scratch/cds2.log" 2>&1 || { cat "$scratch/cds2.log"; exit 1; }
if grep -q "^segment" "$scratch/cds2.log"; then echo "FAIL: segment listed without its model"; exit 1; fi
if grep -q "^semantic_map_run" "$scratch/cds2.log"; then echo "FAIL: semantic_map listed without its model"; exit 1; fi
smk --configfile "$src/workflow/config/terrain_mvs.yaml" --config "bin=$bin" "out=$scratch/mvs" \
  --profile "$src/workflow/profiles/slurm" >"$scratch/mvs.log" 2>&1 || { cat "$scratch/mvs.log"; exit 1; }
# 2 trajectories x (3 heights + 2 more reliefs); the dynamic domain and the global range on each.
check generate 10 "$scratch/mvs.log"; check mvs_depth 20 "$scratch/mvs.log"; check paper_table 1 "$scratch/mvs.log"
# Its imported estimates come from the shared data folder ("{shared}"): a stand-in with the two
# files, then none (the imports are left out, not an error).
mkdir -p "$scratch/shared/data/trajectories/evo_test_data"
for f in freiburg1_xyz-groundtruth.txt freiburg1_xyz-rgbdslam.txt fr2_desk_groundtruth.txt fr2_desk_ORB.txt; do
  echo "0 0 0 0 0 0 0 1" >"$scratch/shared/data/trajectories/evo_test_data/$f"
done
smk --configfile "$src/workflow/config/semantic_octomap.yaml" --config "bin=$bin" "out=$scratch/oct" \
  "shared_root=$scratch/shared" >"$scratch/oct.log" 2>&1 || { cat "$scratch/oct.log"; exit 1; }
# 10 static + 10 dynamic generated sequences x 3 vio_run methods (the third reads map_objects'
# dynamic masks: one map_objects run per sequence, never on the GT-only files); 2 imported
# estimates on their GT files; one octree benchmark.
check generate 20 "$scratch/oct.log"; check run_tool 60 "$scratch/oct.log"; check import_trajectory 2 "$scratch/oct.log"
check evaluate 62 "$scratch/oct.log"; check map_objects 20 "$scratch/oct.log"; check octree_bench 1 "$scratch/oct.log"
smk --configfile "$src/workflow/config/semantic_octomap.yaml" --config "bin=$bin" "out=$scratch/oct2" \
  "shared_root=$scratch/no_shared" >"$scratch/oct2.log" 2>&1 || { cat "$scratch/oct2.log"; exit 1; }
check run_tool 60 "$scratch/oct2.log"; check evaluate 60 "$scratch/oct2.log"
if grep -q "^import_trajectory" "$scratch/oct2.log"; then echo "FAIL: imports listed without their files"; exit 1; fi
smk --configfile "$src/workflow/config/object_mot.yaml" --config "bin=$bin" "out=$scratch/obj" >"$scratch/obj.log" 2>&1 ||
  { cat "$scratch/obj.log"; exit 1; }
check generate 10 "$scratch/obj.log"; check map_objects 10 "$scratch/obj.log"; check eval_objects 10 "$scratch/obj.log"
echo "workflow dry runs: ci, study, slurm profile, cdsfusion, semantic_octomap, object_mot and terrain_mvs matrices: ok"
