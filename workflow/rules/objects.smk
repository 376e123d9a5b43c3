# Object maps (config `objects`: {methods: {name: "map_objects flags"}, sequences: [names]}):
# map_objects with the generated sequence's own instance masks as the segmentation (the generator's
# instances/ and labels/), then eval_objects against the sequence's gt_objects.json / gt_tracks.txt.
# OUT/objects/<method>/<seq>/ is one map_objects --out, OUT/objects_eval/<method>/<seq>/ its scores.
OBJECTS = config.get("objects") or {}


def objects_sequences():
    return OBJECTS.get("sequences", list(SEQUENCES)) if OBJECTS else []


def objects_results():
    return [f"{OUT}/objects_eval/{m}/{s}/objects_metrics.json" for m in OBJECTS.get("methods", {})
            for s in objects_sequences()]


rule map_objects:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/objects/{{obj_method}}/{{seq}}/objects.json",
    params:
        args=lambda wc: OBJECTS["methods"][wc.obj_method],
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{OUT}/logs/map_objects_{{obj_method}}_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/map_objects --dataset {input} --segmentation {input} --out {params.out} "
        "{params.args} > {log} 2>&1"


rule eval_objects:
    input:
        est=f"{OUT}/objects/{{obj_method}}/{{seq}}/objects.json",
        data=lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/objects_eval/{{obj_method}}/{{seq}}/objects_metrics.json",
    params:
        est_dir=lambda wc, input: os.path.dirname(input.est),
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{OUT}/logs/eval_objects_{{obj_method}}_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/eval_objects --est {input.est} --tracks {params.est_dir}/tracks.txt "
        "--dataset {input.data} --out {params.out} > {log} 2>&1"
