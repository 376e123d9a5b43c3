# A seed paper's table analogue (config `paper`): workflow/scripts/paper_tables.py reads the
# study's results (compare table, run.json files, depth metrics) and writes OUT/tables/<paper>.{md,csv,tex,json}
# beside the paper's own numbers (workflow/paper/<paper>.yaml, quoted from the paper).


def paper_inputs():
    inputs = mvs_results() + semantic_results() + octree_results() + objects_results()
    if METHODS:
        inputs.append(f"{OUT}/compare/compare_table.json")
    return inputs


if PAPER:

    rule paper_table:
        input:
            paper_inputs(),
        output:
            f"{OUT}/tables/{PAPER}.md",
        params:
            study_config=config.get("config_file", ""),
            command=config.get("command", ""),
        log:
            f"{OUT}/logs/paper_table.log",
        shell:
            "python3 workflow/scripts/paper_tables.py {PAPER} --out_root {OUT} "
            "--reference workflow/paper/{PAPER}.yaml --semantic_enabled {SEMANTIC_ENABLED} "
            "--models_root {MODELS_ROOT} --study_config '{params.study_config}' --command '{params.command}' > {log} 2>&1 || {{ cat {log} >&2; exit 1; }}"
