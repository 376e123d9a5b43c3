# Object maps (config `objects`: {methods: {name: "map_objects flags"}, sequences: [names],
# baseline, max_regression}): map_objects with the generated sequence's own instance masks as the
# segmentation (the generator's instances/ and labels/), then eval_objects against the sequence's
# gt_objects.json / gt_tracks.txt. OUT/objects/<method>/<seq>/ is one map_objects --out,
# OUT/objects_eval/<method>/<seq>/ its scores, OUT/objects_compare/ their eval_objects --compare
# and, with a baseline, OUT/objects_gate/ its regression gate (a regression fails the job).
OBJECTS = config.get("objects") or {}


def objects_sequences():
    """The config's objects sequences, else every sequence that is a dataset (not a ground-truth file)."""
    if not OBJECTS:
        return []
    return OBJECTS.get("sequences", [s for s in SEQUENCES if not SEQUENCES[s].get("gt_only", False)])


def objects_evals():
    return [f"{OUT}/objects_eval/{m}/{s}/objects_metrics.json" for m in OBJECTS.get("methods", {})
            for s in objects_sequences()]


def objects_results():
    evals = objects_evals()
    if not evals:
        return []
    targets = evals + [f"{OUT}/objects_compare/compare_table.json"]
    if OBJECTS.get("baseline"):
        targets.append(f"{OUT}/objects_gate/regression_table.json")
    return targets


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


rule objects_compare:
    input:
        objects_evals(),
    output:
        f"{OUT}/objects_compare/compare_table.json",
    params:
        out=f"{OUT}/objects_compare",
        inputs=lambda wc, input: " ".join(os.path.dirname(p) for p in input),
    log:
        f"{OUT}/logs/objects_compare.log",
    shell:
        "rm -rf {params.out} && {BIN}/eval_objects --compare {params.inputs} --out {params.out} > {log} 2>&1"


rule objects_gate:
    input:
        objects_evals(),
    output:
        f"{OUT}/objects_gate/regression_table.json",
    params:
        baseline=OBJECTS.get("baseline", ""),
        max_regression=OBJECTS.get("max_regression", config.get("max_regression", 10)),
        out=f"{OUT}/objects_gate",
        inputs=lambda wc, input: " ".join(os.path.dirname(p) for p in input),
    log:
        f"{OUT}/logs/objects_gate.log",
    shell:
        "rm -rf {params.out} && {BIN}/eval_objects --compare {params.inputs} --baseline {params.baseline} "
        "--max_regression {params.max_regression} --out {params.out} > {log} 2>&1 || {{ cat {log} >&2; exit 4; }}"
