# Local execution: what `make paper` passes (`snakemake --profile profiles/local`). Used only
# when asked for with --profile; the per-rule resources are the rules' own
# (workflow/rules/*.smk), default-resources the rest. Execution settings only; the science is
# in config/config.yaml.
cores: 2
rerun-incomplete: true
show-failed-logs: true
latency-wait: 5
printshellcmds: false
default-resources:
  mem_mb: 1000
  runtime: 10
