# Local execution: what `make paper` passes (`snakemake --profile profiles/local`). Used only
# when asked for with --profile; the per-rule resources every run gets are in the workflow
# profile, workflow/profiles/default/config.yaml. Execution settings only; the science is in
# config/config.yaml.
cores: 2
rerun-incomplete: true
show-failed-logs: true
latency-wait: 5
printshellcmds: false
default-resources:
  mem_mb: 1000
  runtime: 10
