# mvs_depth runs (config `mvs`: {methods: {name: "mvs_depth flags"}, sequences: [names]}):
# OUT/mvs/<method>/<seq>/ is one mvs_depth --out; its depth_metrics.json is the result.


def mvs_sequences():
    return MVS.get("sequences", list(SEQUENCES)) if MVS else []


def mvs_results():
    return [f"{OUT}/mvs/{m}/{s}/depth_metrics.json" for m in MVS.get("methods", {}) for s in mvs_sequences()]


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
