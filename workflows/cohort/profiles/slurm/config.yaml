# A Snakemake profile for a Slurm cluster: `pip install
# snakemake-executor-plugin-slurm`, then
#   snakemake -s workflows/cohort/Snakefile --profile workflows/cohort/profiles/slurm
# Each case is one Slurm job with the rule's threads and mem_mb estimate.
executor: slurm
jobs: 100
retries: 1
latency-wait: 60
default-resources:
  slurm_partition: "compute"
  runtime: 120
