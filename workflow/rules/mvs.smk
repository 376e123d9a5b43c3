# mvs_depth runs (config `mvs`: {methods: {name: "mvs_depth flags"}, sequences: [names], baseline,
# max_regression}): OUT/mvs/<method>/<seq>/ is one mvs_depth --out; its depth_metrics.json is the
# result. With a baseline (an earlier OUT/mvs_compare/compare_table.json) the rule mvs_gate gates
# them (mvs_depth --compare --baseline; target OUT/mvs_gate/regression_table.json).


def mvs_sequences():
    return MVS.get("sequences", list(SEQUENCES)) if MVS else []


def mvs_runs():
    return [f"{OUT}/mvs/{m}/{s}/depth_metrics.json" for m in MVS.get("methods", {}) for s in mvs_sequences()]


def mvs_results():
    runs = mvs_runs()
    return runs + [f"{OUT}/mvs_gate/regression_table.json"] if runs and MVS.get("baseline") else runs


rule mvs_depth:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/mvs/{{mvs_method}}/{{seq}}/depth_metrics.json",
    params:
        args=lambda wc: MVS["methods"][wc.mvs_method],
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{OUT}/logs/mvs_{{mvs_method}}_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/mvs_depth --dataset {input} --out {params.out} {params.args} > {log} 2>&1"


rule mvs_gate:
    input:
        mvs_runs(),
    output:
        f"{OUT}/mvs_gate/regression_table.json",
    params:
        baseline=MVS.get("baseline", ""),
        max_regression=MVS.get("max_regression", config.get("max_regression", 10)),
        out=f"{OUT}/mvs_gate",
        inputs=lambda wc, input: " ".join(os.path.dirname(p) for p in input),
    log:
        f"{OUT}/logs/mvs_gate.log",
    shell:
        "rm -rf {params.out} && {BIN}/mvs_depth --compare {params.inputs} --baseline {params.baseline} "
        "--max_regression {params.max_regression} --out {params.out} > {log} 2>&1 || {{ cat {log} >&2; exit 4; }}"


rule mvs_compare:
    input:
        mvs_runs(),
    output:
        f"{OUT}/mvs_compare/compare_table.json",
    params:
        out=f"{OUT}/mvs_compare",
        inputs=lambda wc, input: " ".join(os.path.dirname(p) for p in input),
    log:
        f"{OUT}/logs/mvs_compare.log",
    shell:
        "rm -rf {params.out} && {BIN}/mvs_depth --compare {params.inputs} --out {params.out} > {log} 2>&1"
