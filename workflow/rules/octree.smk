# Occupancy octree timing and pictures (config `octree`: {sequences: [names], frames, stride,
# max_range_m, resolutions: [m, ...], picture_resolution_m}): bench_octree (liboctomap's
# insertPointCloud against fuse_octree's insertion, same scans, same run) writes
# OUT/octree/<seq>/bench.json; fuse_octree with the sequence's class images renders
# OUT/pictures/<seq>_octree.png.
OCTREE = config.get("octree") or {}


def octree_results():
    seqs = OCTREE.get("sequences", [])
    return [f"{OUT}/octree/{s}/bench.json" for s in seqs] + [f"{OUT}/pictures/{s}_octree.png" for s in seqs]


rule octree_bench:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/octree/{{seq}}/bench.json",
    params:
        frames=OCTREE.get("frames", 30),
        stride=OCTREE.get("stride", 1),
        max_range=OCTREE.get("max_range_m", 4.0),
        resolutions=" ".join(str(r) for r in OCTREE.get("resolutions", [0.05])),
    log:
        f"{OUT}/logs/octree_bench_{{seq}}.log",
    shell:
        "{BIN}/bench_octree {input} {params.frames} {params.stride} {params.max_range} {params.resolutions} "
        "--table {output} > {log} 2>&1"


rule octree_picture:
    input:
        lambda wc: dataset_of(wc.seq),
    output:
        f"{OUT}/pictures/{{seq}}_octree.png",
    params:
        out=f"{OUT}/octree/{{seq}}/map",
        res=OCTREE.get("picture_resolution_m", 0.05),
    log:
        f"{OUT}/logs/octree_picture_{{seq}}.log",
    shell:
        "rm -rf {params.out} && {BIN}/fuse_octree --dataset {input} --labels {input} --resolution_m {params.res} "
        "--out {params.out} > {log} 2>&1 && {BIN}/render_mesh_png {params.out}/occupied.ply {output} 960 720 35 40 "
        "--color_by label --label_set {params.out}/labels.csv >> {log} 2>&1"
