# Snakemake profile for a Slurm cluster (Snakemake's own executor, `--slurm`, 7.19+):
#   snakemake -s workflow/Snakefile --configfile STUDY.yaml --profile workflow/profiles/slurm
# Each rule becomes one sbatch job; set the partition/account for your cluster here or with
# --default-resources on the command line. The tools are single-node; the binaries (config `bin`)
# and the study's `out` must be on a file system the nodes share.
slurm: true
jobs: 64
latency-wait: 60
rerun-incomplete: true
default-resources:
  - slurm_partition=main
  - runtime=60
  - mem_mb=8000
  - cpus_per_task=2
