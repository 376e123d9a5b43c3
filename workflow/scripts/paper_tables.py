#!/usr/bin/env python3
"""The seed papers' table analogues from a study's results (workflow/rules/paper.smk).

    paper_tables.py PAPER --out_root OUT --reference workflow/paper/PAPER.yaml
                    [--study_config STUDY.yaml] [--command "..."] [--semantic_enabled True|False]

Reads only what the study's tools wrote (eval_ate's compare_table.json, each run's run.json,
mvs_depth's depth_metrics.json) and the paper's own numbers (the reference YAML, quoted from the
paper), and writes OUT/tables/<table>.{md,csv,tex,json} plus OUT/tables/PAPER.md (all tables of
the paper, with the command, the data and the seeds). Numbers come from the runs; a value a run
did not produce is left empty and said so, never filled in.
"""
import argparse
import csv
import json
import math
import os
import re
import statistics
import sys

import yaml


def read_result_table(path):
    """An io/table.h result table (JSON) as a list of dicts."""
    with open(path) as f:
        table = json.load(f)
    return [{c: row.get(c) for c in table["columns"]} for row in table["rows"]]


def read_json(path):
    with open(path) as f:
        return json.load(f)


def fmt(value, digits=3):
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.{digits}f}"
    return str(value)


def median(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    return statistics.median(values) if values else None


def mean(values):
    values = [v for v in values if v is not None and math.isfinite(v)]
    return statistics.fmean(values) if values else None


class Table:
    def __init__(self, name, title, columns):
        self.name, self.title, self.columns, self.rows = name, title, columns, []

    def add(self, row):
        assert len(row) == len(self.columns), (self.name, row)
        self.rows.append(row)

    def markdown(self):
        lines = [f"**{self.title}**", "", "| " + " | ".join(self.columns) + " |",
                 "| " + " | ".join("---" for _ in self.columns) + " |"]
        lines += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in self.rows]
        return "\n".join(lines) + "\n"

    def latex(self):
        esc = lambda s: re.sub(r"([_%&#])", r"\\\1", str(s))
        lines = ["\\begin{table}", "\\centering", f"\\caption{{{esc(self.title)}}}",
                 "\\begin{tabular}{" + "l" * len(self.columns) + "}", "\\hline",
                 " & ".join(esc(c) for c in self.columns) + " \\\\", "\\hline"]
        lines += [" & ".join(esc(fmt(v)) for v in row) + " \\\\" for row in self.rows]
        lines += ["\\hline", "\\end{tabular}", "\\end{table}"]
        return "\n".join(lines) + "\n"

    def write(self, folder):
        base = os.path.join(folder, self.name)
        with open(base + ".md", "w") as f:
            f.write(self.markdown())
        with open(base + ".csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(self.columns)
            w.writerows([[fmt(v, 6) for v in row] for row in self.rows])
        with open(base + ".tex", "w") as f:
            f.write(self.latex())
        with open(base + ".json", "w") as f:
            json.dump({"title": self.title, "columns": self.columns, "rows": self.rows}, f, indent=1)


def split_sequence(name):
    """'wheeled_fast_s3' -> ('wheeled_fast', '3')."""
    m = re.fullmatch(r"(.+)_s(\d+)", name)
    return (m.group(1), m.group(2)) if m else (name, "")


def run_json(out_root, method, sequence, seed):
    path = os.path.join(out_root, "runs", method, sequence, f"seed_{seed}", "run.json")
    return read_json(path) if os.path.exists(path) else None


def cdsfusion_rows(out_root):
    """(method, style) -> {ate: [...], success: [...], frontend_ms: [...], sequences: [...]}."""
    groups = {}
    rule = "ATE RMSE < 0.05 m and every frame posed"
    for row in read_result_table(os.path.join(out_root, "compare", "compare_table.json")):
        method, _, seed = row["method"].partition("@")
        style, _ = split_sequence(row["sequence"])
        g = groups.setdefault((method, style), {"ate": [], "success": [], "frontend_ms": [], "sequences": []})
        ate = row.get("ate_rmse_m")
        posed = row.get("completion_poses")
        g["ate"].append(ate)
        g["success"].append(ate is not None and ate < 0.05 and posed is not None and posed >= 1.0)
        g["sequences"].append(row["sequence"])
        run = run_json(out_root, method, row["sequence"], seed)
        if run is not None:
            g["frontend_ms"].append(run["results"].get("frontend_ms", {}).get("mean_ms"))
    return groups, rule


def cdsfusion_tables(args, ref):
    groups, rule = cdsfusion_rows(args.out_root)
    methods = sorted({m for m, _ in groups}, key=lambda m: (len(m), m))
    styles = [s for s in ref["style_to_dataset"] if any(st == s for _, st in groups)]
    styles += sorted({s for _, s in groups} - set(styles))
    t4 = Table("cdsfusion_table4_ate", "CDSFusion Table 4 analogue: ATE RMSE (m), median over the sequences of each style",
               ["style", "sequences", *[f"ours {m}" for m in methods], "paper dataset", "paper VINS-Mono",
                "paper VINS-RGBD", "paper CDSFusion"])
    t2 = Table("cdsfusion_table2_success", f"CDSFusion Table 2 analogue: success rate ({rule})",
               ["style", "sequences", *[f"ours {m}" for m in methods], "paper dataset", "paper VINS-Mono",
                "paper FAST-VINS-Mono"])
    t5 = Table("cdsfusion_table5_frontend", "CDSFusion Tables 3/5 analogue: VIO front-end ms per frame (mean over frames, median over sequences)",
               ["style", *[f"ours {m}" for m in methods], "paper dataset", "paper VINS-RGBD", "paper CDSFusion"])
    for style in styles:
        dataset = ref["style_to_dataset"].get(style, "") or ""
        p4 = ref["table4_ate_m"].get(dataset, {})
        p2 = ref["table2_success"].get(dataset, {})
        p5 = ref["table5_frontend_ms"].get(dataset, {})
        count = max(len(groups.get((m, style), {"ate": []})["ate"]) for m in methods)
        t4.add([style, count, *[median(groups.get((m, style), {"ate": []})["ate"]) for m in methods], dataset,
                p4.get("VINS-Mono"), p4.get("VINS-RGBD"), p4.get("CDSFusion")])
        succ = []
        for m in methods:
            s = groups.get((m, style), {"success": []})["success"]
            succ.append(f"{sum(s)}/{len(s)}" if s else None)
        t2.add([style, count, *succ, dataset, p2.get("VINS-Mono"), p2.get("FAST-VINS-Mono")])
        t5.add([style, *[median(groups.get((m, style), {"frontend_ms": []})["frontend_ms"]) for m in methods],
                dataset, p5.get("VINS-RGBD"), p5.get("CDSFusion")])
    return [t4, t2, t5]


def semantic_run(sem_root, seq, mode):
    path = os.path.join(sem_root, seq, mode, "run.json")
    return read_json(path) if os.path.exists(path) else None


def semantic_tables(args, ref):
    """Tables 6-7: seconds per frame of segment alone, fuse_tsdf alone, the two in turn, and
    semantic_map (both in one process) sequential, pipelined and with only the keyframes segmented."""
    sem_root = os.path.join(args.out_root, "semantic")
    paper_seg, paper_map = ref["table7_segmentation_s"], ref["table6_semantic_map_s"]
    t = Table("cdsfusion_table6_7_semantic",
              "CDSFusion Tables 6-7 analogue: seconds per frame (whole run / frames fused; keyframes row also per "
              "keyframe segmented). segment alone: frame_total mean; fuse alone: fuse_tsdf --labels total / frames; "
              "two tools: their sum; semantic_map sequential / pipelined (segmenting frame k+1 while fusing frame k) "
              "/ keyframes (every frame fused, the --label_stride keyframes segmented): run wall / frames, CPU beside",
              ["sequence", "frames", "ours segment s", "ours fuse s", "ours segment + fuse (two tools) s",
               "ours semantic_map sequential s", "ours semantic_map pipelined s", "pipelined CPU s",
               "keyframes: frames fused / segmented", "ours keyframes s per frame", "ours keyframes s per keyframe",
               "paper CDSFusion segment s (room / office)", "paper CDSFusion map s (room / office)",
               "paper GDSSLAM map s (room / office)"])
    if not args.semantic_enabled or not os.path.isdir(sem_root):
        return [t], [f"Tables 6-7 not produced: the segmentation model is not under {args.models_root}."]
    notes = []
    for seq in sorted(os.listdir(sem_root)):
        seg = semantic_run(sem_root, seq, "segment")
        fuse = semantic_run(sem_root, seq, "fuse")
        if seg is None or fuse is None:
            continue
        seg_s = seg["timings"]["frame_total"]["mean_ms"] / 1000
        fuse_s = fuse["timings"]["total_s"] / fuse["results"]["frames_fused"]
        runs = {m: semantic_run(sem_root, seq, m) for m in ("sequential", "pipelined", "keyframes")}
        per_frame = {m: (r["results"]["s_per_frame"] if r else None) for m, r in runs.items()}
        pipe, key = runs["pipelined"], runs["keyframes"]
        t.add([seq, seg["timings"]["frame_total"]["count"], seg_s, fuse_s, seg_s + fuse_s, per_frame["sequential"],
               per_frame["pipelined"], pipe["results"]["cpu_s"] / pipe["results"]["frames_fused"] if pipe else None,
               f"{key['results']['frames_fused']} / {key['results']['frames_segmented']}" if key else None,
               per_frame["keyframes"], key["results"]["s_per_keyframe"] if key else None,
               f"{paper_seg['room']['CDSFusion']} / {paper_seg['office']['CDSFusion']}",
               f"{paper_map['room']['CDSFusion']} / {paper_map['office']['CDSFusion']}",
               f"{paper_map['room']['GDSSLAM']} / {paper_map['office']['GDSSLAM']}"])
        if pipe:
            notes.append(f"{seq}: semantic_map command: `{pipe.get('command_line', '')}`")
    return [t], notes


def terrain_mvs_tables(args, ref):
    mvs_root = os.path.join(args.out_root, "mvs")
    cols = ["within_1pct", "outlier", "rmse_m", "mean_abs", "density"]
    t = Table("terrain_mvs_table1", "004 Table 1 analogue: depth accuracy per flying height and relief (pooled over keyframes)",
              ["sequence", "method", "keyframes", "within 1 % (%)", "outliers (%)", "RMSE (m)", "mean error (m)",
               "density (%)", "s per keyframe (median)"])
    for method in sorted(os.listdir(mvs_root)) if os.path.isdir(mvs_root) else []:
        for seq in sorted(os.listdir(os.path.join(mvs_root, method))):
            folder = os.path.join(mvs_root, method, seq)
            rows = read_result_table(os.path.join(folder, "depth_metrics.json"))
            pooled = next((r for r in rows if str(r.get("image", r.get("frame", ""))) == "all"), None)
            run = read_json(os.path.join(folder, "run.json"))
            ms = run.get("timings", {}).get("patch_match", {}).get("median_ms")
            keyframes = len(rows) - (1 if pooled else 0)
            vals = [pooled.get(k) if pooled else None for k in mvs_metric_keys(rows, cols)]
            t.add([seq, method, keyframes, *vals, ms / 1000 if ms is not None else None])
    paper = Table("terrain_mvs_paper", "004 Tables 1-2 as printed (TX2 GPU, 800-1200 m heights, 100-300 m relief)",
                  ["row", "within 1 % (%)", "outliers (%)", "RMSE (m)", "density (%)", "s per keyframe"])
    for row in ref.get("rows", []):
        paper.add([row["name"], row.get("within_1pct"), row.get("outliers"), row.get("rmse_m"), row.get("density"),
                   row.get("s_per_keyframe")])
    return [t, paper]


def mvs_metric_keys(rows, wanted):
    """Column names of depth_metrics.json for the wanted metrics (matched by prefix)."""
    columns = list(rows[0].keys()) if rows else []
    keys = []
    for w in wanted:
        keys.append(next((c for c in columns if c.startswith(w)), w))
    return keys


def semantic_octomap_tables(args, ref):
    groups, _ = cdsfusion_rows(args.out_root)
    methods = sorted({m for m, _ in groups}, key=lambda m: (len(m), m))
    styles = sorted({s for _, s in groups})
    t2 = Table("semantic_octomap_table2_ate", "002 Table 2 analogue: ATE RMSE (cm), median over the sequences of each group",
               ["sequences", "runs", *[f"{m}" for m in methods]])
    for style in styles:
        count = max(len(groups.get((m, style), {"ate": []})["ate"]) for m in methods)
        cells = []
        for m in methods:
            med = median(groups.get((m, style), {"ate": []})["ate"])
            cells.append(100 * med if med is not None else None)
        t2.add([style, count, *cells])
    paper = Table("semantic_octomap_paper_table2", "002 Table 2 as printed (TUM RGB-D, ATE RMSE in cm)",
                  ["sequence", "002", "ORB-SLAM2", "RGBD-SLAMv2"])
    for row in ref["table2_ate_cm"]:
        paper.add([row["sequence"], row["ours_002"], row["ORB-SLAM2"], row["RGBD-SLAMv2"]])
    octree = Table("semantic_octomap_octree_timing", "002 Figs. 16-18 analogue: whole-scan insertion per frame against liboctomap insertPointCloud (same scans, same run)",
                   ["sequence", "resolution (m)", "method", "frames", "ms per frame (median)", "CPU ms (median)",
                    "memory (MB)", "speedup vs OctoMap", "cells differing (%)"])
    octree_root = os.path.join(args.out_root, "octree")
    for seq in sorted(os.listdir(octree_root)) if os.path.isdir(octree_root) else []:
        bench = os.path.join(octree_root, seq, "bench.json")
        if not os.path.exists(bench):
            continue
        for r in read_result_table(bench):
            differ = 100.0 * r["cells_differing"] / r["cells_octomap"] if r["cells_octomap"] else None
            octree.add([seq, r["resolution_m"], r["method"], r["frames"], r["ms_per_frame_median"],
                        r["cpu_ms_per_frame_median"], r["memory_mb"], r["speedup_vs_octomap"], differ])
    notes = [f"002's timing figures: {ref['octomap_figures']}"]
    if args.study_config and os.path.exists(args.study_config):
        with open(args.study_config) as f:
            cfg = yaml.safe_load(f)
        for name, spec in cfg.get("methods", {}).items():
            if spec["tool"] == "import" and name not in methods:
                notes.append(f"{name}: its estimates were not found (the shared data folder is absent), so its rows are missing")
    return [t2, paper, octree], notes


def metric_value_table(path):
    """A (metric, value) result table (eval_objects' objects_metrics.json) as a dict."""
    return {r["metric"]: r["value"] for r in read_result_table(path)}


def object_mot_tables(args, ref):
    root = os.path.join(args.out_root, "objects_eval")
    keys = [("mAP@0.25", "mAP@0.25"), ("mAR@0.25", "mAR@0.25"), ("mAP@0.5", "mAP@0.5"), ("mAR@0.5", "mAR@0.5"),
            ("mean_center_error_m@0.25", "centre error (m)"), ("mean_yaw_error_deg@0.25", "yaw error (deg)"),
            ("mean_yaw_error_elongated_deg@0.25", "yaw error, elongated (deg)"), ("mota", "MOTA"),
            ("idf1", "IDF1"), ("id_switches", "ID switches"), ("jitter_center_m", "jitter (m)")]
    t1 = Table("object_mot_table1_3", "003 Tables 1-3 analogue: 3D boxes (AP/AR at 3D IoU 0.25 / 0.5, VoteNet protocol), "
               "centre and yaw error of matches, tracks (CLEAR-MOT, IDF1) and static-box jitter; median over sequences",
               ["method", "sequences", *[label for _, label in keys]])
    per_seq = Table("object_mot_sequences", "Per sequence", ["method", "sequence", *[label for _, label in keys]])
    classes = {}
    for method in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        rows = []
        for seq in sorted(os.listdir(os.path.join(root, method))):
            folder = os.path.join(root, method, seq)
            m = metric_value_table(os.path.join(folder, "objects_metrics.json"))
            rows.append(m)
            per_seq.add([method, seq, *[m.get(k) for k, _ in keys]])
            cpath = os.path.join(folder, "objects_classes.json")
            for r in read_result_table(cpath) if os.path.exists(cpath) else []:
                if r["class"] != "mean":
                    classes.setdefault((method, r["class"]), []).append(r)
        t1.add([method, len(rows), *[median([r.get(k) for r in rows]) for k, _ in keys]])
    tc = Table("object_mot_classes", "Per class (mean over sequences where the class has GT boxes)",
               ["method", "class", "sequences", "AP@0.25", "AR@0.25", "AP@0.5", "AR@0.5", "003 Table 1 AP@0.25"])
    for (method, name), rs in sorted(classes.items()):
        paper_row = ref.get("table1_classes", {}).get(name, {})
        tc.add([method, name, len(rs), mean([r.get("AP@0.25") for r in rs]), mean([r.get("AR@0.25") for r in rs]),
                mean([r.get("AP@0.5") for r in rs]), mean([r.get("AR@0.5") for r in rs]),
                paper_row.get("AP_0.25") / 100 if paper_row else None])
    paper = Table("object_mot_paper", "003 Tables 1-3 as printed (SUN RGB-D; AP/AR in %, ATE in m, AOE in rad)",
                  ["table", "mAP@0.25", "mAR@0.25", "mAP@0.5", "mAR@0.5", "mATE (m)", "mAOE (rad)"])
    for name in ("table1_means", "table2_means"):
        r = ref[name]
        paper.add([name.split("_")[0], r["mAP_0.25"], r["mAR_0.25"], r["mAP_0.50"], r["mAR_0.50"], None, None])
    paper.add(["table3", None, None, None, None, ref["table3"]["mATE_m"], ref["table3"]["mAOE_rad"]])
    return [t1, tc, per_seq, paper]


def study_description(path):
    if not path or not os.path.exists(path):
        return []
    with open(path) as f:
        cfg = yaml.safe_load(f)
    lines = []
    for block in cfg.get("sequence_matrix", []):
        axes = ", ".join(f"{k} in {v}" for k, v in block["axes"].items())
        lines.append(f"- data: `dataset synth {block.get('generate', '')}` with {axes}")
    for name, spec in cfg.get("sequences", {}).items():
        lines.append(f"- data: {name}: " + (f"`dataset synth {spec['generate']}`" if "generate" in spec else spec["path"]))
    for name, spec in cfg.get("methods", {}).items():
        if spec["tool"] == "import":
            files = ", ".join(f"{seq}: {path}" for seq, path in spec["trajectories"].items())
            lines.append(f"- method {name}: imported estimates ({files})")
        else:
            lines.append(f"- method {name}: `{spec['tool']} {spec.get('args', '')}`".rstrip() + ", tool seeds " +
                         str(cfg.get("seeds", [1])))
    for name, flags in (cfg.get("mvs", {}) or {}).get("methods", {}).items():
        lines.append(f"- method {name}: `mvs_depth {flags}`")
    for name, flags in (cfg.get("objects", {}) or {}).get("methods", {}).items():
        lines.append(f"- method {name}: `map_objects --segmentation <the sequence> {flags}`, then `eval_objects --dataset <the sequence>`")
    return lines


PAPERS = {"cdsfusion": [cdsfusion_tables, semantic_tables], "terrain_mvs": [terrain_mvs_tables],
          "semantic_octomap": [semantic_octomap_tables], "object_mot": [object_mot_tables]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paper", choices=sorted(PAPERS))
    ap.add_argument("--out_root", required=True)
    ap.add_argument("--reference", required=True)
    ap.add_argument("--study_config", default="")
    ap.add_argument("--command", default="")
    ap.add_argument("--semantic_enabled", default="False")
    ap.add_argument("--models_root", default="../shared/models")
    args = ap.parse_args()
    args.semantic_enabled = args.semantic_enabled == "True"
    with open(args.reference) as f:
        ref = yaml.safe_load(f)
    folder = os.path.join(args.out_root, "tables")
    os.makedirs(folder, exist_ok=True)
    tables, notes = [], []
    for build in PAPERS[args.paper]:
        result = build(args, ref)
        if isinstance(result, tuple):
            tables += result[0]
            notes += result[1]
        else:
            tables += result
    for t in tables:
        t.write(folder)
    lines = [f"# {ref.get('paper', args.paper)}: semslam's analogue", ""]
    if args.command:
        lines.append(f"- command: `{args.command}`")
    lines += study_description(args.study_config)
    lines += [f"- {n}" for n in ref.get("differences", [])]
    lines += [f"- {n}" for n in notes]
    lines.append("")
    for t in tables:
        lines += [t.markdown(), f"([csv]({t.name}.csv), [tex]({t.name}.tex), [json]({t.name}.json))", ""]
    with open(os.path.join(folder, f"{args.paper}.md"), "w") as f:
        f.write("\n".join(lines))
    # What report.py looks for: which of the folder's .md files is the paper's page.
    with open(os.path.join(folder, "paper.json"), "w") as f:
        json.dump({"paper": args.paper, "page": f"{args.paper}.md", "tables": [t.name for t in tables]}, f, indent=1)
    print(f"paper_tables: {args.paper}: {len(tables)} tables in {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
