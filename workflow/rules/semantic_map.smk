# Semantic map per frame (config `semantic_map`: {sequences: [names], segment: "flags", fuse:
# "flags", map: "flags", keyframes: "flags", model_config, model_dir}): the CDSFusion Tables 6-7
# analogue. segment on the selected frames with the shared model, then fuse_tsdf --labels on the
# same frames (each tool alone: OUT/semantic/<seq>/{segment,fuse}/run.json); semantic_map (segment
# + fuse_tsdf in one process, docs/tools/semantic_map.md) with the `map` flags, --sequential
# (OUT/semantic/<seq>/sequential) and pipelined (.../pipelined), and with the `keyframes` flags
# (every frame fused, only the --label_stride keyframes segmented: .../keyframes).
# Left out (SEMANTIC_ENABLED false) when MODELS_ROOT lacks the model.

SEMANTIC_MAP_MODES = {"sequential": SEMANTIC.get("map", "") + " --sequential", "pipelined": SEMANTIC.get("map", ""),
                      "keyframes": SEMANTIC.get("keyframes", "")}


def semantic_results():
    if not SEMANTIC_ENABLED:
        return []
    seqs = SEMANTIC.get("sequences", [])
    return ([f"{OUT}/semantic/{s}/fuse/run.json" for s in seqs] +
            [f"{OUT}/semantic/{s}/{m}/run.json" for s in seqs for m in SEMANTIC_MAP_MODES] +
            [f"{OUT}/pictures/{s}_semantic_mesh.png" for s in seqs] +
            [f"{OUT}/viewer/{s}/index.html" for s in seqs])


rule segment:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/semantic/{{seq}}/segment/run.json",
    params:
        args=SEMANTIC.get("segment", ""),
        out=lambda wc, output: os.path.dirname(output[0]),
    threads: workflow.cores
    log:
        f"{OUT}/logs/segment_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/segment --dataset {input} --model_config {SEMANTIC_MODEL} "
        "--models_root {MODELS_ROOT} --out {params.out} {params.args} > {log} 2>&1"


rule fuse_semantic:
    input:
        data=lambda wc: dataset_of(wc.seq),
        seg=f"{OUT}/semantic/{{seq}}/segment/run.json",
    output:
        f"{OUT}/semantic/{{seq}}/fuse/run.json",
    params:
        args=SEMANTIC.get("fuse", ""),
        seg=lambda wc, input: os.path.dirname(input.seg),
        out=lambda wc, output: os.path.dirname(output[0]),
    threads: workflow.cores
    log:
        f"{OUT}/logs/fuse_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/fuse_tsdf --dataset {input.data} --labels {params.seg} --out {params.out} "
        "{params.args} > {log} 2>&1"


# semantic_map in each mode. The timed rules (segment, fuse_semantic, semantic_map_run) take every
# core (threads: workflow.cores), so that no other job of the study runs beside them.
rule semantic_map_run:
    input:
        data=lambda wc: dataset_of(wc.seq),
        after=f"{OUT}/semantic/{{seq}}/fuse/run.json",
    output:
        f"{OUT}/semantic/{{seq}}/{{mode}}/run.json",
    wildcard_constraints:
        mode="sequential|pipelined|keyframes",
    params:
        args=lambda wc: SEMANTIC_MAP_MODES[wc.mode],
        out=lambda wc, output: os.path.dirname(output[0]),
    threads: workflow.cores
    log:
        f"{OUT}/logs/semantic_map_{{seq}}_{{mode}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/semantic_map --dataset {input.data} --model_config {SEMANTIC_MODEL} "
        "--models_root {MODELS_ROOT} --out {params.out} {params.args} > {log} 2>&1"


# The report's pictures of the semantic mesh (class colours, RGB) and its 3D viewer page.
rule semantic_pictures:
    input:
        f"{OUT}/semantic/{{seq}}/fuse/run.json",
    output:
        semantic=f"{OUT}/pictures/{{seq}}_semantic_mesh.png",
        rgb=f"{OUT}/pictures/{{seq}}_rgb_mesh.png",
    params:
        fuse=lambda wc, input: os.path.dirname(input[0]),
    log:
        f"{OUT}/logs/pictures_{{seq}}.log",
    shell:
        "{BIN}/render_mesh_png {params.fuse}/mesh.ply {output.semantic} 960 720 35 40 --color_by label "
        "--label_set {params.fuse}/labels.csv > {log} 2>&1 && "
        "{BIN}/render_mesh_png {params.fuse}/mesh.ply {output.rgb} 960 720 35 40 --color_by vertex >> {log} 2>&1"


rule semantic_viewer:
    input:
        f"{OUT}/semantic/{{seq}}/fuse/run.json",
    output:
        f"{OUT}/viewer/{{seq}}/index.html",
    params:
        fuse=lambda wc, input: os.path.dirname(input[0]),
        out=lambda wc, output: os.path.dirname(output[0]),
        gt=lambda wc: f"--gt_trajectory {OUT}/data/{wc.seq}/groundtruth.txt" if "generate" in SEQUENCES[wc.seq] else "",
    log:
        f"{OUT}/logs/viewer_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/view_scene --mesh {params.fuse}/mesh.ply {params.gt} --out {params.out} > {log} 2>&1"
