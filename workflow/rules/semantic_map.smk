# Semantic map per frame (config `semantic_map`: {sequences: [names], segment: "flags", fuse:
# "flags", model_config, model_dir}): segment on the selected frames with the shared model, then
# fuse_tsdf --labels on the same frames. OUT/semantic/<seq>/{segment,fuse}/run.json hold the
# per-frame timings. Left out (SEMANTIC_ENABLED false) when MODELS_ROOT lacks the model.


def semantic_results():
    if not SEMANTIC_ENABLED:
        return []
    return [f"{OUT}/semantic/{s}/fuse/run.json" for s in SEMANTIC.get("sequences", [])]


rule segment:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/semantic/{{seq}}/segment/run.json",
    params:
        args=SEMANTIC.get("segment", ""),
        out=lambda wc, output: os.path.dirname(output[0]),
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
    log:
        f"{OUT}/logs/fuse_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/fuse_tsdf --dataset {input.data} --labels {params.seg} --out {params.out} "
        "{params.args} > {log} 2>&1"
