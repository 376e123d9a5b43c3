# Reconstruction (config `reconstruction`: {methods: {name: "fuse_tsdf flags"}, sequences: [names],
# eval: "eval_completeness flags", baseline, max_regression}): fuse_tsdf on the sequence's own
# poses and depth (OUT/reconstruction/<method>/<seq>/mesh.ply), eval_completeness against the
# generated sequence's scene_mesh.ply (OUT/reconstruction_eval/<method>/<seq>/), merged by
# eval_completeness --compare (OUT/reconstruction_compare/) and, with a baseline, gated
# (OUT/reconstruction_gate/; a regression fails the job naming method, sequence and metric).
# "{dataset}" in the flags is the sequence's folder (e.g. --labels {dataset}).
RECONSTRUCTION = config.get("reconstruction") or {}


def reconstruction_sequences():
    return RECONSTRUCTION.get("sequences", list(SEQUENCES)) if RECONSTRUCTION else []


def reconstruction_evals():
    return [f"{OUT}/reconstruction_eval/{m}/{s}/metrics_table.json" for m in RECONSTRUCTION.get("methods", {})
            for s in reconstruction_sequences()]


def reconstruction_results():
    if not reconstruction_evals():
        return []
    targets = [f"{OUT}/reconstruction_compare/compare_table.json"]
    if RECONSTRUCTION.get("baseline"):
        targets.append(f"{OUT}/reconstruction_gate/regression_table.json")
    return targets


rule fuse_reconstruction:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/reconstruction/{{rec_method}}/{{seq}}/mesh.ply",
    params:
        args=lambda wc: RECONSTRUCTION["methods"][wc.rec_method].replace("{dataset}", dataset_of(wc.seq)),
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{OUT}/logs/fuse_reconstruction_{{rec_method}}_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/fuse_tsdf --dataset {input} --out {params.out} {params.args} > {log} 2>&1"


rule eval_reconstruction:
    input:
        rec=f"{OUT}/reconstruction/{{rec_method}}/{{seq}}/mesh.ply",
        data=lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/reconstruction_eval/{{rec_method}}/{{seq}}/metrics_table.json",
    params:
        args=lambda wc: RECONSTRUCTION.get("eval", "").replace("{dataset}", dataset_of(wc.seq)),
        out=lambda wc, output: os.path.dirname(output[0]),
    log:
        f"{OUT}/logs/eval_reconstruction_{{rec_method}}_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/eval_completeness --rec {input.rec} --gt {input.data}/scene_mesh.ply "
        "--table_formats md,csv,json --out {params.out} {params.args} > {log} 2>&1"


rule reconstruction_compare:
    input:
        reconstruction_evals(),
    output:
        f"{OUT}/reconstruction_compare/compare_table.json",
    params:
        out=f"{OUT}/reconstruction_compare",
        inputs=lambda wc, input: " ".join(os.path.dirname(p) for p in input),
    log:
        f"{OUT}/logs/reconstruction_compare.log",
    shell:
        "rm -rf {params.out} && {BIN}/eval_completeness --compare {params.inputs} --out {params.out} > {log} 2>&1"


rule reconstruction_gate:
    input:
        reconstruction_evals(),
    output:
        f"{OUT}/reconstruction_gate/regression_table.json",
    params:
        baseline=RECONSTRUCTION.get("baseline", ""),
        max_regression=RECONSTRUCTION.get("max_regression", config.get("max_regression", 10)),
        out=f"{OUT}/reconstruction_gate",
        inputs=lambda wc, input: " ".join(os.path.dirname(p) for p in input),
    log:
        f"{OUT}/logs/reconstruction_gate.log",
    shell:
        "rm -rf {params.out} && {BIN}/eval_completeness --compare {params.inputs} --baseline {params.baseline} "
        "--max_regression {params.max_regression} --out {params.out} > {log} 2>&1 || {{ cat {log} >&2; exit 4; }}"
