# Local execution (what `make paper` uses: `snakemake --profile profiles/default --cores 2`).
# Execution settings only; the science is in config/config.yaml.
cores: 2
rerun-incomplete: true
show-failed-logs: true
latency-wait: 5
printshellcmds: false
default-resources:
  mem_mb: 1000
  runtime: 10
